<launch>
  <!-- Shelf completion (thesis 6.2.5-6.2.6): the actionlib server /shelf_completion/complete
       (iropro/CompleteShelf) re-runs the latest demonstration of the named actions at every
       empty cell of the grid that the shelf node's ~confirm returns, then checks every cell.
       Needs iropro_core (demonstrations via ~export, scenes via ~detect_world), the shelf node
       and the arms (the robot's own interface: the simulator or a Baxter). The board it checks against is the shelf
       config's, loaded as ~params like the shelf node's. -->
  <arg name="config" default="$(find iropro)/config/shelf.yaml"/>
  <arg name="workcell_file" default=""/>
  <arg name="tolerance" default="0.01"/>        <!-- m: a cell counts as done within this -->
  <arg name="speed_fraction" default="0.7"/>
  <node pkg="iropro" type="shelf_completion" name="shelf_completion" output="screen"
        respawn="true" respawn_delay="2">
    <param name="config_file" value="$(arg config)"/>
    <rosparam command="load" file="$(arg config)"/>
    <param name="workcell_file" value="$(arg workcell_file)"/>
    <param name="confirm_service" value="shelf/confirm"/>
    <param name="detect_service" value="iropro_core/detect_world"/>
    <param name="export_service" value="iropro_core/export"/>
    <param name="relax_service" value="iropro_core/relax_arm"/>   <!-- the core holds a zero-g arm -->
    <param name="robot_namespace" value="robot"/>
    <param name="trajectory_margin" value="10.0"/>
    <param name="goal_tolerance" value="0.001"/>
    <param name="speed_fraction" value="$(arg speed_fraction)"/>
    <param name="tolerance" value="$(arg tolerance)"/>
    <param name="supply_timeout" value="10.0"/>   <!-- s to wait for the next object at the supply -->
    <param name="supply_poll" value="0.5"/>
  </node>
</launch>
