cmake_minimum_required(VERSION 3.16)
project(sar)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Warnings are errors in the project's own code (not in generated or third-party code).
set(SAR_WARNINGS -Wall -Wextra -Wpedantic -Werror)

find_package(catkin REQUIRED COMPONENTS roscpp sar_msgs std_msgs geometry_msgs sensor_msgs
  nav_msgs tf2_ros tf2_msgs cv_bridge actionlib)

catkin_package(CATKIN_DEPENDS roscpp sar_msgs std_msgs geometry_msgs sensor_msgs nav_msgs)

# Each C++ module lives in cpp_nodes/<module>/ with its own CMakeLists.txt: a ROS-free core
# library, gtests of the core, and thin *_node.cpp adapters.
add_subdirectory(cpp_nodes)
