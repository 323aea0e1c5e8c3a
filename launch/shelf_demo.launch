<launch>
  <!-- Shelf completion as a demo (docs/SHELF.md): the simulated cell with the shelf board and a
       supply of cubes at posC, the teaching core (ground-truth perception by default), the shelf
       node and shelf_completion. Teach one or two placements (GUI or core services), specify on
       /shelf/specify, then send the action names to /shelf_completion/complete:
         roslaunch iropro shelf_demo.launch gui:=true
         rostopic pub -1 /shelf_completion/complete/goal iropro/CompleteShelfActionGoal \
           '{goal: {actions: [place1], rows: 0}}'
       For everything else as well (perception, planner, the GUI), use iropro.launch with
       scene:=$(find iropro)/config/scenes/shelf.yaml and include shelf_completion.launch. -->
  <arg name="gui" default="false"/>                <!-- the pybullet window -->
  <arg name="realtime" default="true"/>
  <arg name="db_path" default=""/>                 <!-- empty: $ROS_HOME/iropro.db -->
  <arg name="perception" default="ground_truth"/>  <!-- or segment (then launch perception.launch) -->
  <include file="$(find iropro)/launch/sim.launch">
    <arg name="gui" value="$(arg gui)"/>
    <arg name="realtime" value="$(arg realtime)"/>
    <arg name="scene" value="$(find iropro)/config/scenes/shelf.yaml"/>
  </include>
  <include file="$(find iropro)/launch/core.launch">
    <arg name="db_path" value="$(arg db_path)"/>
    <arg name="perception" value="$(arg perception)"/>
  </include>
  <include file="$(find iropro)/launch/shelf.launch"/>
  <include file="$(find iropro)/launch/shelf_completion.launch"/>
</launch>
