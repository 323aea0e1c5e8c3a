# Small C++ helpers shared by the C++ components (perception, planner node).
add_library(iropro_common landmark.cpp)
add_dependencies(iropro_common ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
target_link_libraries(iropro_common ${catkin_LIBRARIES})
install(TARGETS iropro_common
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
