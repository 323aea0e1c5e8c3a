<launch>
  <!-- The teaching core: every user operation as a service under iropro_core/, plan execution
       as the action iropro_core/execute. docs/CORE_API.md is the contract. It drives the robot
       only through the robot's own interface (robot/...: a Baxter or the simulator) and
       perception through an iropro/Segment service. Respawned when it dies: its work is in
       the database. -->
  <arg name="db_path" default=""/>            <!-- empty: $ROS_HOME/iropro.db -->
  <arg name="perception" default="segment"/>  <!-- segment (the camera) | ground_truth (simulator only) -->
  <arg name="workcell_file" default=""/>
  <arg name="robot_namespace" default="robot"/>  <!-- where the robot's topics are (relative, or /robot) -->
  <!-- demonstrations are also saved as recordings (.csv + .bag) here; empty: $ROS_HOME/iropro_recordings -->
  <arg name="recordings_dir" default=""/>
  <!-- more folders of recordings to learn from (':'-separated): the study's, by default -->
  <arg name="recordings_dirs" default="$(find iropro)/test/data/demos"/>

  <!-- ground truth: a stand-in for tabletop_segmentation that asks the simulator -->
  <node if="$(eval perception == 'ground_truth')" pkg="iropro" type="ground_truth_segmentation"
        name="ground_truth_segmentation" respawn="true" respawn_delay="1">
    <param name="ground_truth_service" value="sim/get_ground_truth"/>
  </node>

  <node pkg="iropro" type="iropro_core" name="iropro_core" output="screen" respawn="true"
        respawn_delay="2">
    <param name="db_path" value="$(arg db_path)"/>
    <param name="workcell_file" value="$(arg workcell_file)"/>
    <param name="domain_name" value="iropro"/>
    <param name="segment_service" value="tabletop_segmentation/segment"
           if="$(eval perception == 'segment')"/>
    <param name="segment_service" value="ground_truth_segmentation/segment"
           if="$(eval perception == 'ground_truth')"/>
    <param name="trust_types" value="$(eval perception == 'ground_truth')"/>
    <param name="segment_timeout" value="5.0"/>
    <param name="robot_namespace" value="$(arg robot_namespace)"/>
    <param name="enable_robot" value="true"/>      <!-- enable a disabled robot before moving it -->
    <param name="zero_g_timeout" value="1.0"/>     <!-- s: zero-g ends this long after the core stops -->
    <param name="planner_service" value="planner/plan"/>
    <param name="planner_time_limit" value="10.0"/>
    <param name="planner_call_margin" value="5.0"/>
    <!-- seconds for a shortest plan (thesis-size problems: up to 6 objects on 4 positions);
         when it runs out the planner's fast search answers, and the plan says so -->
    <param name="optimal_time_limit" value="5.0"/>
    <param name="trajectory_margin" value="10.0"/>
    <param name="goal_tolerance" value="0.005"/>   <!-- rad per joint: a keyframe is reached -->
    <param name="speed_fraction" value="0.7"/>  <!-- of the joint velocity limits (workcell: 0.7) -->
    <param name="grasp_distance" value="0.03"/>
    <!-- a failed step (ExecutePlan on_failure "replan"): plan again from what is seen, at most
         this many times per execution -->
    <param name="max_replans" value="3"/>
    <param name="save_recordings" value="true"/>
    <param name="recordings_dir" value="$(arg recordings_dir)"/>
    <param name="recordings_dirs" value="$(arg recordings_dirs)"/>
  </node>
</launch>
