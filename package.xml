<?xml version="1.0"?>
<package format="3">
  <name>iropro</name>
  <version>0.1.0</version>
  <description>
    interactive Robot Programming for a two-armed Baxter: teach pick-and-place actions by
    demonstration, infer their preconditions and effects, and reuse them through a compiled
    Fast-Forward task planner; a pybullet Baxter simulator stands in for the hardware.
  </description>
  <maintainer email="iropro@example.org">iropro developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- ROS packages used by the C++ and the Python nodes -->
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>baxter_core_msgs</depend>   <!-- the robot's interface (interfaces/ when the system lacks it) -->
  <depend>control_msgs</depend>       <!-- FollowJointTrajectory (interfaces/ when the system lacks it) -->
  <depend>geometry_msgs</depend>
  <depend>pcl_conversions</depend>
  <depend>roscpp</depend>
  <depend>rospy</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>trajectory_msgs</depend>
  <depend>visualization_msgs</depend>

  <!-- system libraries of the C++ parts (perception) -->
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>libpcl-all-dev</depend>
  <depend>yaml-cpp</depend>

  <!-- what the nodes and launch files use at run time -->
  <exec_depend>interactive_markers</exec_depend>  <!-- the GUI's marker server -->
  <exec_depend>robot_state_publisher</exec_depend>  <!-- sim.launch -->
  <exec_depend>rosbag</exec_depend>               <!-- demonstrations saved as rosbags -->
  <exec_depend>rosgraph_msgs</exec_depend>        <!-- the simulator's /clock -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rviz</exec_depend>                 <!-- iropro.launch rviz:=true -->
  <exec_depend>tf</exec_depend>                   <!-- tf.transformations in the demo's pictures -->
  <exec_depend>python3-matplotlib</exec_depend>   <!-- the shelf study's plots -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>       <!-- the demo's pictures -->
  <exec_depend>python3-rospkg</exec_depend>       <!-- finding the package's files -->
  <exec_depend>python3-yaml</exec_depend>
  <!-- pybullet (the simulator and the core's kinematics) has no Debian package on Debian 12:
       tools/setup_deps.sh installs it into the venv from PyPI (tools/requirements.txt) -->

  <test_depend>genmsg</test_depend>               <!-- the MD5 test recomputes a sum -->
  <test_depend>python3-pytest</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
</package>
