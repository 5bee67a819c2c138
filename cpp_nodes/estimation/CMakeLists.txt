# Estimation: the Rover's odom- and map-frame EKFs (TR 5.2.2, docs/estimation.md).
# sar_estimation_core has no ROS dependency; the node is a thin adapter.
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(sar_estimation_core STATIC src/ekf.cpp src/fusion.cpp)
target_include_directories(sar_estimation_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sar_estimation_core PUBLIC Eigen3::Eigen sar_common)
target_compile_options(sar_estimation_core PRIVATE ${SAR_WARNINGS})

sar_add_node(state_estimator SOURCES state_estimator_node.cpp LIBS sar_estimation_core sar_common_ros)

sar_add_gtest(test_estimation SOURCES test/test_estimation.cpp LIBS sar_estimation_core)
if(TARGET test_estimation)
  target_compile_definitions(test_estimation PRIVATE
    SAR_ESTIMATOR_SCHEMA="${CMAKE_CURRENT_SOURCE_DIR}/config/state_estimator.yaml")
endif()
