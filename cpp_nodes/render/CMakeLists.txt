# Render: the per-pixel ray casting of the simulator's cameras (sim/camera.py), as a shared library
# the simulator's Python loads with ctypes (sim/raycast_native.py). No ROS, no dependencies.
add_library(sar_raycast SHARED src/raycast.cpp)
target_include_directories(sar_raycast PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# -fno-math-errno: sqrt need not set errno, so that the sphere loop vectorises
target_compile_options(sar_raycast PRIVATE ${SAR_WARNINGS} -fno-math-errno)
# beside the nodes, where sim/raycast_native.py looks for it
set_target_properties(sar_raycast PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/sar)
