<?xml version="1.0"?>
<package format="3">
  <name>baxter_core_msgs</name>
  <version>1.2.0</version>
  <description>
    The part of Rethink Robotics' baxter_core_msgs that iropro uses (robot state, joint
    commands, end effector command, state and properties), field for field and
    with the same MD5 sums as the robot's, so that iropro talks to a real Baxter.
  </description>
  <maintainer email="iropro@example.org">iropro developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
</package>
