# Tabletop perception: the PCL pipeline as a library, the ROS node and the segment_pcd command.
# PCL, OpenCV and yaml-cpp are found in the top-level CMakeLists.txt (catkin_package exports them).

add_library(iropro_perception
  horizontal_plane_finder.cpp
  table_model.cpp
  surface_patches.cpp
  object_grouping.cpp
  segment_refinement.cpp
  upright_box_fitter.cpp
  pile_interpreter.cpp
  table_leveler.cpp
  tabletop_params.cpp
  tabletop_segmenter.cpp
  params_file.cpp
  segmentation_json.cpp
  segmentation_image.cpp
  ros_conversion.cpp
  labelled_objects.cpp)
target_include_directories(iropro_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS}
                           ${YAML_CPP_INCLUDE_DIR})
target_compile_definitions(iropro_perception PUBLIC ${PCL_DEFINITIONS})
target_link_libraries(iropro_perception iropro_common ${catkin_LIBRARIES} ${PCL_LIBRARIES} ${OpenCV_LIBS}
                      ${YAML_CPP_LIBRARIES})
add_dependencies(iropro_perception ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

# The node (launch/perception.launch starts it as tabletop_segmentation).
add_executable(tabletop_segmentation tabletop_segmentation_node.cpp)
target_link_libraries(tabletop_segmentation iropro_perception ${catkin_LIBRARIES})
add_dependencies(tabletop_segmentation ${PROJECT_NAME}_generate_messages_cpp)

# rosrun iropro segment_pcd FILE.pcd --json
add_executable(segment_pcd segment_pcd.cpp)
target_link_libraries(segment_pcd iropro_perception)
set_target_properties(segment_pcd tabletop_segmentation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS iropro_perception segment_pcd tabletop_segmentation
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
