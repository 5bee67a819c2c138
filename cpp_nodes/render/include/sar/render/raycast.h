// The per-pixel part of the simulator's camera (sim/camera.py, RayCaster._geometry): one ray per
// pixel centre intersected with the arena's inside, the floor plane, boxes and spheres, writing the
// depth along the optical axis and the face code of the nearest hit. A C interface, so that the
// simulator's Python loads it with ctypes (sim/raycast_native.py); no ROS, no allocation.
//
// Semantics are those of the numpy caster, which stays the reference (tests/unit/
// test_sim_raycast_native.py compares the two): the same culling windows, the same float32 ray
// arithmetic, the same tie rules between faces.
#pragma once

#include <cstdint>

extern "C" {

// Version of the interface below; sim/raycast_native.py refuses a library of another version.
int sar_raycast_version();

// Scene mode of `sar_raycast`.
enum SarRaycastMode {
  SAR_RAYCAST_EMPTY = 0,  // nothing but the shapes given (depth +inf, code 0 elsewhere)
  SAR_RAYCAST_ROOM =
      1,  // the camera strictly inside the box [0, room]: codes 0 open top,
          // 1 floor, 2 wall x = 0, 3 wall x = room_x, 4 wall y = 0, 5 wall y = room_y
  SAR_RAYCAST_FLOOR = 2,  // the plane z = 0 seen from a camera at z >= 0: code 1
};

// width x height pixels; pinhole fx, fy, cx, cy; origin[3] (world); rot[9] row-major, its columns
// the optical x, y, z axes in the world. Boxes: centre[3], rotation[9] (row-major, box → world),
// half extents[3] and the code of its -x face (faces: base + 0 (-x), 1 (+x), 2 (-y), 3 (+y),
// 4 (-z), 5 (+z)); spheres: centre[3], radius and code. `depth` (float32) and `code` (int32) are
// row-major height x width and are fully written. Returns 0, or -1 on a bad argument.
int sar_raycast(int width, int height, double fx, double fy, double cx, double cy,
                const double* origin, const double* rot, int mode, const double* room, int n_boxes,
                const double* box_centres, const double* box_rots, const double* box_halves,
                const int32_t* box_codes, int n_spheres, const double* sphere_centres,
                const double* sphere_radii, const int32_t* sphere_codes, float* depth,
                int32_t* code);

// A two-input look-up: out[i] = table[a[i] * 256 + b[i]] for i < n (`table`: 65536 bytes). The
// camera's pixel noise is one (RayCaster._noise: a = the pixel, b = its random byte). `out` may be
// `a` or `b`. Returns 0, or -1 on a bad argument.
int sar_lut2(int64_t n, const uint8_t* a, const uint8_t* b, const uint8_t* table, uint8_t* out);
}
