cmake_minimum_required(VERSION 3.10)
project(iropro)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  actionlib
  actionlib_msgs
  baxter_core_msgs
  control_msgs
  geometry_msgs
  message_generation
  pcl_conversions
  roscpp
  rospy
  sensor_msgs
  std_msgs
  std_srvs
  tf2
  tf2_eigen
  tf2_geometry_msgs
  tf2_ros
  trajectory_msgs
  visualization_msgs)

# System libraries of the C++ parts (perception), found here so that catkin_package exports
# them to packages that use iropro's libraries.
find_package(Eigen3 REQUIRED)
find_package(PCL REQUIRED COMPONENTS common io filters features kdtree search sample_consensus
             segmentation surface)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)

catkin_python_setup()

# The shared vocabulary: every .msg/.srv/.action in these folders (no list to keep in sync).
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs sensor_msgs std_msgs trajectory_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES iropro_common iropro_perception iropro_planner
  CATKIN_DEPENDS actionlib actionlib_msgs baxter_core_msgs control_msgs geometry_msgs
                 message_runtime pcl_conversions roscpp rospy sensor_msgs std_msgs std_srvs
                 tf2 tf2_eigen tf2_ros trajectory_msgs visualization_msgs
  DEPENDS EIGEN3 OpenCV PCL YAML_CPP)

include_directories(include ${catkin_INCLUDE_DIRS})
# The system libraries' headers, for every target here (iropro_perception's headers include PCL's
# and OpenCV's; the tests that link it need them too). Not exported by a target's PUBLIC include
# paths: catkin_package's DEPENDS hands them to other packages.
include_directories(SYSTEM ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIR})

# C++ components, one folder each under src/ (headers under include/iropro/<component>/).
foreach(component common planner perception)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/src/${component}/CMakeLists.txt")
    add_subdirectory(src/${component})
  endif()
endforeach()

# Python node entry points: every executable file in scripts/ gets a devel-space relay that runs
# it with the configured PYTHON_EXECUTABLE (the venv), whatever python3 is first on PATH, and is
# installed to lib/iropro.
file(GLOB IROPRO_SCRIPTS RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/scripts/*")
list(SORT IROPRO_SCRIPTS)
#catkin_lint: ignore_once argument_error (catkin_lint does not expand the glob: the list is full)
catkin_install_python(PROGRAMS ${IROPRO_SCRIPTS}
                      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# What the nodes read at run time, found through ROS (rospkg) in <prefix>/share/iropro (msg/,
# srv/ and action/ are installed by add_*_files). Trailing slashes: in the workspace these
# folders are links to the checkout's, and their contents are what is installed.
foreach(dir config launch rviz scenarios urdf)
  install(DIRECTORY ${dir}/ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/${dir})
endforeach()
install(DIRECTORY include/${PROJECT_NAME}/
        DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # The Python unit tests (pytest, no master), so that `catkin_make run_tests` and ctest run
  # them with the rest; results in test_results/iropro/pytest-python.xml.
  catkin_run_tests_target("pytest" "python" "pytest-python.xml"
    COMMAND "${PYTHON_EXECUTABLE} -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/test/python -q -p no:cacheprovider --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-python.xml -o junit_family=xunit1"
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}")
  # Integration tests: every launch-style .test file in test/ros.
  file(GLOB IROPRO_ROSTESTS RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/test/ros/*.test")
  list(SORT IROPRO_ROSTESTS)
  foreach(t ${IROPRO_ROSTESTS})
    add_rostest(${t})
  endforeach()
  # C++ unit tests live beside their component's tests: test/<component>/CMakeLists.txt.
  foreach(component foundation planner perception)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/test/${component}/CMakeLists.txt")
      add_subdirectory(test/${component})
    endif()
  endforeach()
endif()
