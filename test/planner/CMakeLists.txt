# The planner's gtests, and the plan validator they (and bench/planner.py) use.
set(IROPRO_PLANNER_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../data")

add_library(iropro_plan_validator STATIC plan_validator.cpp)
target_link_libraries(iropro_plan_validator iropro_planner)

# iropro_validate_plan DOMAIN PROBLEM PLAN, for the benchmark (installed beside the planner, so
# `rosrun iropro iropro_validate_plan` works from an install space built with the tests too).
add_executable(iropro_validate_plan validate_plan_main.cpp)
target_link_libraries(iropro_validate_plan iropro_plan_validator)
install(TARGETS iropro_validate_plan RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

foreach(t test_pddl_parser test_grounder test_search test_optimal test_landmarks test_width test_planner_cli)
  catkin_add_gtest(${t} ${t}.cpp)
  if(TARGET ${t})
    target_link_libraries(${t} iropro_plan_validator iropro_planner)
    target_compile_definitions(${t} PRIVATE IROPRO_TEST_DATA="${IROPRO_PLANNER_TEST_DATA}"
                               IROPRO_FF_PATH="$<TARGET_FILE:iropro_ff>")
    add_dependencies(${t} iropro_ff)
  endif()
endforeach()
