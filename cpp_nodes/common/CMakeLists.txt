# Common: parameter schemas of C++ nodes, read from the node's YAML schema (the format of
# sar_common/params.py). sar_common has no ROS dependency; sar_common_ros reads the parameter
# server and has the TF lookup that waits without stalling with a stopped clock.
find_package(yaml-cpp REQUIRED)

add_library(sar_common STATIC src/param_schema.cpp)
target_include_directories(sar_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sar_common PUBLIC yaml-cpp)
target_compile_options(sar_common PRIVATE ${SAR_WARNINGS})

add_library(sar_common_ros STATIC src/ros_params.cpp src/tf_wait.cpp)
target_include_directories(sar_common_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(sar_common_ros PUBLIC sar_common ${catkin_LIBRARIES})
target_compile_options(sar_common_ros PRIVATE ${SAR_WARNINGS})
# Schema files are read from the source tree the node was built from: the launcher and
# `./sar docs` read the same files there, and the workspace has no install space.
target_compile_definitions(sar_common_ros PRIVATE SAR_PACKAGE_DIR="${PROJECT_SOURCE_DIR}")

sar_add_gtest(test_common_params SOURCES test/test_param_schema.cpp LIBS sar_common)
sar_add_gtest(test_common_ros_params SOURCES test/test_ros_params.cpp LIBS sar_common_ros)
sar_add_gtest(test_common_tf_wait SOURCES test/test_tf_wait.cpp LIBS sar_common_ros)
