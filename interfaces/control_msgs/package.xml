<?xml version="1.0"?>
<package format="3">
  <name>control_msgs</name>
  <version>1.5.2</version>
  <description>
    The part of ros-controls' control_msgs that iropro uses (the FollowJointTrajectory action
    and JointTolerance), field for field and with the same MD5 sums, for systems whose
    distribution does not ship control_msgs (Debian).
  </description>
  <maintainer email="iropro@example.org">iropro developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>
</package>
