<launch>
  <!-- The task planner as a service: /planner/plan (iropro/Plan), PDDL text in, plan out. -->
  <arg name="time_limit" default="10.0"/>
  <arg name="memory_limit_mb" default="2048"/>
  <arg name="optimal_time_limit" default="3.0"/>
  <node pkg="iropro" type="planner_node" name="planner" output="screen" respawn="true"
        respawn_delay="1">
    <!-- seconds per request when the request's own time_limit is 0 -->
    <param name="time_limit" value="$(arg time_limit)"/>
    <!-- resident-memory budget of the node while it plans (MB, 0 = none) -->
    <param name="memory_limit_mb" value="$(arg memory_limit_mb)"/>
    <!-- seconds for the optimal search (A* with LM-cut) of a request that asks for a shortest
         plan with optimal_time_limit 0; after that the satisficing search answers, with a warning -->
    <param name="optimal_time_limit" value="$(arg optimal_time_limit)"/>
  </node>
</launch>
