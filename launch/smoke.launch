<launch>
  <!-- The smallest full-stack check: the workcell node answers over ROS, and smoke_check says so. -->
  <arg name="workcell_file" default=""/>
  <node pkg="iropro" type="workcell_node" name="workcell" output="screen" respawn="true">
    <param name="workcell_file" value="$(arg workcell_file)"/>
  </node>
  <node pkg="iropro" type="smoke_check" name="smoke_check" output="screen" required="true">
    <param name="timeout" value="20.0"/>
    <param name="service" value="workcell/landmarks"/>
    <param name="workcell_file" value="$(arg workcell_file)"/>
  </node>
</launch>
