<launch>
  <!-- The task planner as a service: /planner/plan (iropro/Plan), PDDL text in, plan out. -->
  <arg name="time_limit" default="10.0"/>
  <arg name="memory_limit_mb" default="2048"/>
  <arg name="optimal_time_limit" default="3.0"/>
  <arg name="improve_time_limit" default="1.0"/>
  <arg name="search" default="ehc-lama+bfws"/>
  <node pkg="iropro" type="planner_node" name="planner" output="screen" respawn="true"
        respawn_delay="1">
    <!-- CPU seconds per request when the request's own time_limit is 0 (every planner limit
         counts CPU time, as FF does, so a busy machine does not change the search) -->
    <param name="time_limit" value="$(arg time_limit)"/>
    <!-- resident-memory budget of the node while it plans (MB, 0 = none) -->
    <param name="memory_limit_mb" value="$(arg memory_limit_mb)"/>
    <!-- seconds for the optimal search (A* with LM-cut) of a request that asks for a shortest
         plan with optimal_time_limit 0; after that the satisficing search answers, with a warning -->
    <param name="optimal_time_limit" value="$(arg optimal_time_limit)"/>
    <!-- seconds to shorten a satisficing plan (weighted A*, then A* with LM-cut); stops early
         once the plan is proved shortest; 0 = the first plan found -->
    <param name="improve_time_limit" value="$(arg improve_time_limit)"/>
    <!-- the satisficing search (as the search option of iropro_ff): enforced hill-climbing, then
         the landmark search and best-first width search in turns; chosen by bench/planner.py -->
    <param name="search" value="$(arg search)"/>
  </node>
</launch>
