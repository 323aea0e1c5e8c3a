<launch>
  <!-- The simulated work cell: a pybullet Baxter (node `sim`) offering the robot's own
       interface under robot/ (joint states, enable state, per-arm trajectory action and joint
       commands, grippers: docs/SIMULATOR.md), the simulated Kinect under camera/, and its TF
       through robot_state_publisher. Every name is relative: include it in a <group ns="...">
       to run a cell under a namespace. -->
  <arg name="gui" default="false"/>                <!-- a pybullet window; headless (DIRECT) by default -->
  <arg name="camera_rate" default="10.0"/>         <!-- Hz of simulated time -->
  <arg name="camera_width" default="320"/>         <!-- 320x240 or 640x480 -->
  <arg name="camera_height" default="240"/>
  <arg name="scene" default="$(find iropro)/config/scenes/default.yaml"/>
  <arg name="publish_clock" default="true"/>       <!-- /clock; the other nodes then run on sim time -->
  <arg name="realtime" default="true"/>            <!-- false: as fast as the machine allows -->
  <arg name="workcell_file" default=""/>           <!-- empty: config/workcell.yaml -->
  <arg name="start_enabled" default="false"/>      <!-- false: disabled at start, like a Baxter after power-up -->

  <param name="/use_sim_time" value="$(arg publish_clock)"/>
  <param name="robot_description" textfile="$(find iropro)/urdf/baxter.urdf"/>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"
        respawn="true" respawn_delay="1">
    <remap from="joint_states" to="robot/joint_states"/>
    <param name="publish_frequency" value="50.0"/>
  </node>

  <!-- respawned when it dies (its clock resumes where it was: docs/RELIABILITY.md); the
       scene starts again from ~scene, so detect the table before planning again -->
  <node pkg="iropro" type="sim_node" name="sim" output="screen" respawn="true" respawn_delay="1">
    <param name="gui" value="$(arg gui)"/>
    <param name="camera_rate" value="$(arg camera_rate)"/>
    <param name="camera_width" value="$(arg camera_width)"/>
    <param name="camera_height" value="$(arg camera_height)"/>
    <param name="scene" value="$(arg scene)"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <param name="realtime" value="$(arg realtime)"/>
    <param name="physics_rate" value="240.0"/>
    <param name="joint_state_rate" value="100.0"/>
    <param name="workcell_file" value="$(arg workcell_file)"/>
    <param name="start_enabled" value="$(arg start_enabled)"/>
    <param name="robot_namespace" value="robot"/>  <!-- the robot's topics: robot/... as on a Baxter -->
    <param name="camera_namespace" value="camera"/>
  </node>
</launch>
