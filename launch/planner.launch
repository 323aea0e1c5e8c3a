<launch>
  <!-- The task planner as a service: /planner/plan (iropro/Plan), PDDL text in, plan out. -->
  <arg name="time_limit" default="10.0"/>
  <arg name="memory_limit_mb" default="2048"/>
  <node pkg="iropro" type="planner_node" name="planner" output="screen" respawn="true"
        respawn_delay="1">
    <!-- seconds per request when the request's own time_limit is 0 -->
    <param name="time_limit" value="$(arg time_limit)"/>
    <!-- resident-memory budget of the node while it plans (MB, 0 = none) -->
    <param name="memory_limit_mb" value="$(arg memory_limit_mb)"/>
  </node>
</launch>
