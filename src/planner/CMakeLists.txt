# The task planner: a plain C++17 library (no ROS in it), the iropro_ff command and the ROS node.
add_library(iropro_planner STATIC
  sexpr.cpp lifted_task.cpp pddl_parser.cpp
  grounder.cpp ground_task.cpp
  state_registry.cpp successor_generator.cpp
  ff_heuristic.cpp pair_reachability.cpp goal_agenda.cpp
  max_cost_exploration.cpp admissible_heuristics.cpp landmark_graph.cpp landmark_count_heuristic.cpp
  lazy_multi_queue_search.cpp novelty_table.cpp best_first_width_search.cpp interleaved_search.cpp
  enforced_hill_climbing.cpp greedy_best_first_search.cpp astar_search.cpp
  search_limits.cpp planner.cpp)
target_compile_options(iropro_planner PRIVATE -Wall -Wextra)

# Linked statically: a process that starts in about a millisecond and holds under 2 MB on small
# tasks, which is what a per-problem comparison with FF measures.
add_executable(iropro_ff iropro_ff.cpp)
target_link_libraries(iropro_ff iropro_planner -static)

add_executable(planner_node planner_node.cpp)
add_dependencies(planner_node ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
target_link_libraries(planner_node iropro_planner ${catkin_LIBRARIES})

install(TARGETS iropro_ff planner_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS iropro_planner ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
