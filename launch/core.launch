<launch>
  <!-- The teaching core: every user operation as a service under /iropro_core/, plan execution
       as the action /iropro_core/execute. docs/CORE_API.md is the contract. -->
  <arg name="db_path" default=""/>            <!-- empty: $ROS_HOME/iropro.db -->
  <arg name="perception" default="segment"/>  <!-- segment | ground_truth (simulator only) -->
  <arg name="workcell_file" default=""/>
  <node pkg="iropro" type="iropro_core" name="iropro_core" output="screen">
    <param name="db_path" value="$(arg db_path)"/>
    <param name="workcell_file" value="$(arg workcell_file)"/>
    <param name="domain_name" value="iropro"/>
    <param name="perception" value="$(arg perception)"/>
    <param name="segment_service" value="/tabletop_segmentation/segment"/>
    <param name="segment_timeout" value="5.0"/>
    <param name="ground_truth_service" value="/sim/get_ground_truth"/>
    <param name="gripper_service" value="/sim/gripper"/>
    <param name="relax_service" value="/sim/set_relaxed"/>
    <param name="arm_namespace" value="/robot/limb"/>
    <param name="planner_service" value="/planner/plan"/>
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
  </node>
</launch>
