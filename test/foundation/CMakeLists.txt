catkin_add_gtest(test_landmark_utils test_landmark_utils.cpp)
if(TARGET test_landmark_utils)
  target_link_libraries(test_landmark_utils iropro_common ${catkin_LIBRARIES})
endif()
