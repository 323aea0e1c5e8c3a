<launch>
  <!-- Everything for teaching: tabletop perception, the planner, the teaching core, the work
       cell's positions, the shelf node, the GUI and rviz, on the simulator (sim:=true, the
       default) or on a real Baxter (sim:=false; docs/REAL_ROBOT.md says what to start on the
       robot first and how to calibrate the camera).
         roslaunch iropro iropro.launch                       (simulator, rviz on, default scene)
         roslaunch iropro iropro.launch rviz:=false scene:=/path/scene.yaml user:=User6
         roslaunch iropro iropro.launch sim:=false            (a Baxter and a Kinect)
       Each user gets their own work when given their own database (db_path:=...). Every name
       is relative: include this file in a <group ns="..."> to run a cell under a namespace. -->
  <arg name="sim" default="true"/>                 <!-- false: a real Baxter and Kinect -->
  <arg name="rviz" default="true"/>
  <arg name="user" default=""/>
  <arg name="db_path" default=""/>                 <!-- empty: $ROS_HOME/iropro.db -->
  <arg name="perception" default="segment"/>       <!-- segment (the camera) | ground_truth (simulator only) -->
  <!-- dragging a gripper marker: hand (the simulated person pushes the zero-g arm) or robot
       (the core moves the arm there); a real robot has no simulated hand -->
  <arg name="drag" default="$(eval 'hand' if arg('sim') else 'robot')"/>
  <!-- simulator only -->
  <arg name="scene" default="$(find iropro)/config/scenes/default.yaml"/>
  <arg name="sim_gui" default="false"/>            <!-- a pybullet window as well -->
  <arg name="camera_width" default="320"/>
  <arg name="camera_height" default="240"/>
  <!-- real robot only -->
  <arg name="calibration" default="$(find iropro)/config/camera_calibration.launch"/>  <!-- base -> camera_link -->
  <arg name="kinect_cloud" default="/camera/depth_registered/points"/>   <!-- the Kinect driver's registered cloud -->
  <arg name="robot_namespace" default="/robot"/>   <!-- where the Baxter's topics are -->

  <group if="$(arg sim)">
    <include file="$(find iropro)/launch/sim.launch">
      <arg name="scene" value="$(arg scene)"/>
      <arg name="gui" value="$(arg sim_gui)"/>
      <arg name="camera_width" value="$(arg camera_width)"/>
      <arg name="camera_height" value="$(arg camera_height)"/>
    </include>
    <include file="$(find iropro)/launch/perception.launch"/>
    <include file="$(find iropro)/launch/core.launch">
      <arg name="db_path" value="$(arg db_path)"/>
      <arg name="perception" value="$(arg perception)"/>
    </include>
    <include file="$(find iropro)/launch/gui.launch">
      <arg name="user" value="$(arg user)"/>
      <arg name="drag" value="$(arg drag)"/>
    </include>
  </group>

  <group unless="$(arg sim)">
    <!-- the robot publishes its own TF (robot_state_publisher runs on Baxter); wall-clock time -->
    <param name="/use_sim_time" value="false"/>
    <include file="$(arg calibration)"/>
    <include file="$(find iropro)/launch/perception.launch">
      <arg name="cloud" value="$(arg kinect_cloud)"/>
    </include>
    <include file="$(find iropro)/launch/core.launch">
      <arg name="db_path" value="$(arg db_path)"/>
      <arg name="robot_namespace" value="$(arg robot_namespace)"/>
    </include>
    <include file="$(find iropro)/launch/gui.launch">
      <arg name="user" value="$(arg user)"/>
      <arg name="drag" value="$(arg drag)"/>
    </include>
  </group>

  <include file="$(find iropro)/launch/planner.launch"/>
  <node pkg="iropro" type="workcell_node" name="workcell" output="screen" respawn="true"/>
  <include file="$(find iropro)/launch/shelf.launch"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find iropro)/rviz/iropro.rviz"/>
</launch>
