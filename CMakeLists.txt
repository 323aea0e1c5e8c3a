cmake_minimum_required(VERSION 3.10)
project(iropro)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  roscpp rospy std_msgs std_srvs geometry_msgs sensor_msgs visualization_msgs trajectory_msgs
  actionlib_msgs actionlib tf2 tf2_ros tf2_geometry_msgs tf2_eigen pcl_conversions message_generation
  control_msgs baxter_core_msgs)

catkin_python_setup()

# The shared vocabulary: every .msg/.srv/.action in these folders (no list to keep in sync).
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs trajectory_msgs actionlib_msgs)

catkin_package(
  INCLUDE_DIRS include
  CATKIN_DEPENDS roscpp rospy std_msgs std_srvs geometry_msgs sensor_msgs visualization_msgs
                 trajectory_msgs actionlib_msgs actionlib tf2_ros message_runtime)

include_directories(include ${catkin_INCLUDE_DIRS})

# C++ components, one folder each under src/ (headers under include/iropro/<component>/).
foreach(component common planner perception)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${component}/CMakeLists.txt)
    add_subdirectory(src/${component})
  endif()
endforeach()

# Python node entry points: every executable file in scripts/ gets a devel-space relay that runs
# it with the configured PYTHON_EXECUTABLE (the venv), whatever python3 is first on PATH.
file(GLOB IROPRO_SCRIPTS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*)
set(IROPRO_PY_PROGRAMS)
foreach(script ${IROPRO_SCRIPTS})
  if(NOT IS_DIRECTORY ${script})
    file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${script})
    list(APPEND IROPRO_PY_PROGRAMS ${rel})
  endif()
endforeach()
catkin_install_python(PROGRAMS ${IROPRO_PY_PROGRAMS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch config urdf rviz msg srv action DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY include/iropro/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Integration tests: every launch-style .test file in test/ros.
  file(GLOB IROPRO_ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/ros/*.test)
  foreach(t ${IROPRO_ROSTESTS})
    add_rostest(${t})
  endforeach()
  # C++ unit tests live beside their component's tests: test/<component>/CMakeLists.txt.
  foreach(component foundation planner perception)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/${component}/CMakeLists.txt)
      add_subdirectory(test/${component})
    endif()
  endforeach()
endif()
