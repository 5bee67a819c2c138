# Planning: an 8-connected grid A* and an OMPL planner in SE(2) on a costmap, with goal
# adjustment and failure reasons (TR 5.3.1, 6.7). sar_planning_core has no ROS dependency.
find_package(ompl REQUIRED)

add_library(sar_planning_core STATIC
  src/costmap_view.cpp
  src/grid_astar.cpp
  src/planner.cpp)
target_include_directories(sar_planning_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(sar_planning_core SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
# sar_mapping_core: the exact distance transform shared with the costmap.
target_link_libraries(sar_planning_core PUBLIC sar_mapping_core ${OMPL_LIBRARIES})
target_compile_options(sar_planning_core PRIVATE ${SAR_WARNINGS})

# The ROS side: parameters (schema config/planner.yaml, read by sar_common_ros) and the node.
add_library(sar_planning_ros STATIC adapter/planner_params.cpp adapter/planner_ros.cpp)
target_include_directories(sar_planning_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(sar_planning_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(sar_planning_ros PUBLIC sar_planning_core sar_common_ros ${catkin_LIBRARIES})
target_compile_options(sar_planning_ros PRIVATE ${SAR_WARNINGS})
add_dependencies(sar_planning_ros ${catkin_EXPORTED_TARGETS})
sar_add_node(planner SOURCES planner_node.cpp LIBS sar_planning_ros)
# Plan time and length against the grid A* optimum on a world's map (tests/bench/planning.py).
sar_add_node(planning_bench SOURCES bench/planning_bench.cpp LIBS sar_planning_ros sar_mapping_ros)

sar_add_gtest(test_planning_astar SOURCES test/test_astar.cpp LIBS sar_planning_core)
sar_add_gtest(test_planning_planner SOURCES test/test_planner.cpp LIBS sar_planning_core)
