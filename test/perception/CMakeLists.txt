# Perception unit tests (no ROS master): synthetic ray-cast scenes, bad input, settings, the
# recorded clouds of test/data/clouds, and the ROS message conversion.
set(IROPRO_PERCEPTION_TESTS test_synthetic_scenes test_bad_input test_recorded_clouds)
foreach(t ${IROPRO_PERCEPTION_TESTS})
  catkin_add_gtest(${t} ${t}.cpp)
  if(TARGET ${t})
    target_link_libraries(${t} iropro_perception ${catkin_LIBRARIES})
    target_compile_definitions(${t} PRIVATE
      IROPRO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../data/clouds"
      IROPRO_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
  endif()
endforeach()
