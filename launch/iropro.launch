<launch>
  <!-- Everything for teaching in simulation: the pybullet Baxter, tabletop perception, the
       planner, the teaching core, the work cell's positions, the shelf node, the GUI and rviz.
         roslaunch iropro iropro.launch                       (rviz on, default scene)
         roslaunch iropro iropro.launch rviz:=false scene:=/path/scene.yaml user:=User6
       Each user gets their own work when given their own database (db_path:=...). -->
  <arg name="rviz" default="true"/>
  <arg name="scene" default="$(find iropro)/config/scenes/default.yaml"/>
  <arg name="user" default=""/>
  <arg name="db_path" default=""/>                 <!-- empty: $ROS_HOME/iropro.db -->
  <arg name="perception" default="segment"/>       <!-- segment (the camera) | ground_truth (simulator) -->
  <arg name="sim_gui" default="false"/>            <!-- a pybullet window as well -->
  <arg name="camera_width" default="320"/>
  <arg name="camera_height" default="240"/>

  <include file="$(find iropro)/launch/sim.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="gui" value="$(arg sim_gui)"/>
    <arg name="camera_width" value="$(arg camera_width)"/>
    <arg name="camera_height" value="$(arg camera_height)"/>
  </include>
  <include file="$(find iropro)/launch/perception.launch"/>
  <include file="$(find iropro)/launch/planner.launch"/>
  <include file="$(find iropro)/launch/core.launch">
    <arg name="db_path" value="$(arg db_path)"/>
    <arg name="perception" value="$(arg perception)"/>
  </include>
  <node pkg="iropro" type="workcell_node" name="workcell" output="screen"/>
  <include file="$(find iropro)/launch/shelf.launch"/>
  <include file="$(find iropro)/launch/gui.launch">
    <arg name="user" value="$(arg user)"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find iropro)/rviz/iropro.rviz"/>
</launch>
