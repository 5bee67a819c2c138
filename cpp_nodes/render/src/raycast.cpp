// See include/sar/render/raycast.h. Each step mirrors a method of sim/camera.py's RayCaster (named
// in the comments), in the same arithmetic: window bounds in double, per-pixel rays in float32.
#include "sar/render/raycast.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace {

constexpr float kEps = 1e-6f;        // _EPS: nearest accepted hit along a ray
constexpr double kNear = 1e-3;       // _NEAR: near plane of the culling [m]
constexpr double kFloorMinZ = 1e-4;  // _FLOOR_MIN_Z: a camera on the floor sees it this far away
constexpr float kInf = std::numeric_limits<float>::infinity();

// all ones if b, else 0: selections through integer masks, which the compiler vectorises (a
// conditional store or a select on a bool it does not)
inline int32_t mask(bool b) { return -static_cast<int32_t>(b); }

struct Window {
  int r0, r1, c0, c1;
};

struct Image {
  int width, height;
  double fx, fy, cx, cy;
  std::vector<float> u, v;  // ray direction (u[col], v[row], 1) in the optical frame
  float* depth;
  int32_t* code;
};

// 3x3 row-major m (double) as float32, the rays' matrix
struct Mat3f {
  float m[9];
  explicit Mat3f(const double* d) {
    for (int i = 0; i < 9; ++i) m[i] = static_cast<float>(d[i]);
  }
  // component a of the ray of pixel (u, v): m[a,0] u + (m[a,1] v + m[a,2])
  float dir(int a, float u, float v) const {
    return m[3 * a] * u + (m[3 * a + 1] * v + m[3 * a + 2]);
  }
};

// Calls pixel(u, v, depth, code) for every pixel of the window w, row by row (u, v: the
// pixel's ray (u, v, 1) in the optical frame; depth and code: its entries). Branch-free pixel
// bodies are vectorised by the compiler once this is inlined.
template <typename Pixel>
void for_each_pixel(const Image& im, const Window& w, Pixel&& pixel) {
  for (int r = w.r0; r < w.r1; ++r) {
    const float v = im.v[r];
    float* depth = im.depth + static_cast<size_t>(r) * im.width;
    int32_t* code = im.code + static_cast<size_t>(r) * im.width;
    for (int c = w.c0; c < w.c1; ++c) pixel(im.u[c], v, depth[c], code[c]);
  }
}

// RayCaster._room: exit point of each ray from the arena's inside
void room(const Image& im, const Mat3f& m, const double* o_in, const double* size) {
  const double o[3] = {o_in[0], o_in[1], std::max(o_in[2], kFloorMinZ)};
  float lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<float>(-o[a]);
    hi[a] = static_cast<float>(size[a] - o[a]);
  }
  for_each_pixel(
      im, Window{0, im.height, 0, im.width}, [&](float u, float v, float& depth, int32_t& code) {
        const float d0 = m.dir(0, u, v), d1 = m.dir(1, u, v), d2 = m.dir(2, u, v);
        const float i0 = 1.0f / d0, i1 = 1.0f / d1, i2 = 1.0f / d2;
        // (no NaN: lo < 0 < hi, so never 0 * inf)
        const float t0 = std::max(lo[0] * i0, hi[0] * i0), t1 = std::max(lo[1] * i1, hi[1] * i1),
                    t2 = std::max(lo[2] * i2, hi[2] * i2);
        const float best = std::min(std::min(t0, t1), t2);
        // z wins ties, then x, then y; out through the -axis face when the component is negative:
        // floor 1 or the open top 0, walls 2/3 (x) and 4/5 (y)
        const int32_t fz = d2 < 0 ? 1 : 0, fx = d0 >= 0 ? 3 : 2, fy = d1 >= 0 ? 5 : 4;
        const int32_t face = t2 <= best ? fz : (t0 <= best ? fx : fy);
        code = face;
        depth = face != 0 ? best : kInf;
      });
}

// RayCaster._floor: the plane z = 0 from a camera at z >= 0
void floor_plane(const Image& im, const Mat3f& m, const double* o) {
  const float num = static_cast<float>(-std::max(o[2], kFloorMinZ));
  for_each_pixel(im, Window{0, im.height, 0, im.width},
                 [&](float u, float v, float& depth, int32_t& code) {
                   const float dz = m.dir(2, u, v);
                   if (dz < 0) {
                     depth = num / dz;
                     code = 1;
                   }
                 });
}

// the pixel rectangle of [umin, umax] x [vmin, vmax], clamped to the image (the rounding of
// RayCaster._box_windows and _cull; the +-1e6 bound only keeps the casts defined and changes no
// result)
bool clamp_window(const Image& im, double umin, double umax, double vmin, double vmax, Window* w) {
  auto bound = [](double x) { return std::min(1e6, std::max(-1e6, x)); };
  w->c0 = std::max(0, static_cast<int>(std::floor(bound(umin))));
  w->c1 = std::min(im.width, static_cast<int>(std::ceil(bound(umax))) + 1);
  w->r0 = std::max(0, static_cast<int>(std::floor(bound(vmin))));
  w->r1 = std::min(im.height, static_cast<int>(std::ceil(bound(vmax))) + 1);
  return w->c0 < w->c1 && w->r0 < w->r1;
}

// RayCaster._box_windows for one box: the bounding rectangle of its corners in front of the near
// plane and of the points where its edges cross it
bool box_window(const Image& im, const double* o, const double* rot, const double* centre,
                const double* brot, const double* half, Window* w) {
  double p[8][3];
  for (int k = 0; k < 8; ++k) {
    const double local[3] = {(k & 1 ? 1.0 : -1.0) * half[0], (k & 2 ? 1.0 : -1.0) * half[1],
                             (k & 4 ? 1.0 : -1.0) * half[2]};
    double rel[3];
    for (int a = 0; a < 3; ++a) {
      rel[a] = centre[a] + brot[3 * a] * local[0] + brot[3 * a + 1] * local[1] +
               brot[3 * a + 2] * local[2] - o[a];
    }
    for (int i = 0; i < 3; ++i)
      p[k][i] = rel[0] * rot[i] + rel[1] * rot[3 + i] + rel[2] * rot[6 + i];
  }
  double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
  bool any = false;
  auto add = [&](const double* q, double z) {
    const double zz = std::max(z, kNear);
    const double u = im.fx * q[0] / zz + im.cx, v = im.fy * q[1] / zz + im.cy;
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
    any = true;
  };
  for (int k = 0; k < 8; ++k) {
    if (p[k][2] >= kNear) add(p[k], p[k][2]);
  }
  for (int bit = 1; bit <= 4; bit <<= 1) {  // the 12 edges, in _EDGES' order
    for (int a = 0; a < 8; ++a) {
      if (a & bit) continue;
      const int b = a | bit;
      const double za = p[a][2], zb = p[b][2];
      if ((za - kNear) * (zb - kNear) < 0) {
        const double s = (kNear - za) / (zb - za);
        const double q[3] = {p[a][0] + s * (p[b][0] - p[a][0]), p[a][1] + s * (p[b][1] - p[a][1]),
                             p[a][2] + s * (p[b][2] - p[a][2])};
        add(q, q[2]);
      }
    }
  }
  return any && clamp_window(im, umin, umax, vmin, vmax, w);
}

// RayCaster._box: slab test in the box's frame over its window; the face entered sets the code
void box(const Image& im, const double* o, const double* rot, const double* centre,
         const double* brot, const double* half, int32_t base, const Window& w) {
  double ol[3], mt[9];
  bool inside = true;
  for (int a = 0; a < 3; ++a) {  // ol = brot^T (o - centre); mt = brot^T rot
    ol[a] = brot[a] * (o[0] - centre[0]) + brot[3 + a] * (o[1] - centre[1]) +
            brot[6 + a] * (o[2] - centre[2]);
    inside = inside && std::fabs(ol[a]) < half[a];
    for (int j = 0; j < 3; ++j)
      mt[3 * a + j] = brot[a] * rot[j] + brot[3 + a] * rot[3 + j] + brot[6 + a] * rot[6 + j];
  }
  if (inside) return;  // the camera is inside this box: it does not see it
  const Mat3f m(mt);
  float lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<float>(-half[a] - ol[a]);
    hi[a] = static_cast<float>(half[a] - ol[a]);
  }
  for_each_pixel(im, w, [&](float u, float v, float& depth, int32_t& code) {  // branch-free
    const float d0 = m.dir(0, u, v), d1 = m.dir(1, u, v), d2 = m.dir(2, u, v);
    const float i0 = 1.0f / d0, i1 = 1.0f / d1, i2 = 1.0f / d2;
    const float a0 = lo[0] * i0, b0 = hi[0] * i0, a1 = lo[1] * i1, b1 = hi[1] * i1, a2 = lo[2] * i2,
                b2 = hi[2] * i2;
    // a ray along a face's plane gives 0 * inf: numpy's NaN, never a hit
    const int32_t nan = mask(a0 != a0) | mask(b0 != b0) | mask(a1 != a1) | mask(b1 != b1) |
                        mask(a2 != a2) | mask(b2 != b2);
    const float m0 = std::min(a0, b0), m1 = std::min(a1, b1), m2 = std::min(a2, b2);
    const float tfar = std::min(std::min(std::max(a0, b0), std::max(a1, b1)), std::max(a2, b2));
    const float tnear = std::max(std::max(m0, m1), m2);
    const float cur = depth;
    const int32_t hit = ~nan & mask(tnear <= tfar) & mask(tnear > kEps) & mask(tnear < cur);
    // entering through the -axis face when the ray runs along +axis (normal -axis: odd code)
    const int32_t fx = static_cast<int32_t>(d0 > 0), fy = 2 + static_cast<int32_t>(d1 > 0),
                  fz = 4 + static_cast<int32_t>(d2 > 0);
    const int32_t sx = mask(m0 >= tnear), sy = mask(m1 >= tnear);
    const int32_t face = (fx & sx) | (((fy & sy) | (fz & ~sy)) & ~sx);
    depth = hit ? tnear : cur;
    code = (code & ~hit) | ((base + face) & hit);
  });
}

// RayCaster._cull: the image rectangle a sphere can cover
bool sphere_window(const Image& im, const double* o, const double* rot, const double* centre,
                   double radius, Window* w) {
  double p[3];
  for (int i = 0; i < 3; ++i) {
    p[i] = rot[i] * (centre[0] - o[0]) + rot[3 + i] * (centre[1] - o[1]) +
           rot[6 + i] * (centre[2] - o[2]);
  }
  if (p[2] + radius <= 1e-3) return false;
  if (p[2] - radius <= 1e-3) {
    *w = Window{0, im.height, 0, im.width};
    return true;
  }
  const double zs[2] = {p[2] - radius, p[2] + radius};
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (double s : {-radius, radius}) {
    for (double z : zs) {
      xmin = std::min(xmin, (p[0] + s) / z);
      xmax = std::max(xmax, (p[0] + s) / z);
      ymin = std::min(ymin, (p[1] + s) / z);
      ymax = std::max(ymax, (p[1] + s) / z);
    }
  }
  return clamp_window(im, im.fx * xmin + im.cx, im.fx * xmax + im.cx, im.fy * ymin + im.cy,
                      im.fy * ymax + im.cy, w);
}

// RayCaster._sphere
void sphere(const Image& im, const Mat3f& m, const double* o, const double* centre, double radius,
            int32_t face_code, const Window& w) {
  const double oc[3] = {o[0] - centre[0], o[1] - centre[1], o[2] - centre[2]};
  const double cc = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - radius * radius;
  if (cc < 0) return;  // the camera is inside the sphere
  const float ocf[3] = {static_cast<float>(oc[0]), static_cast<float>(oc[1]),
                        static_cast<float>(oc[2])};
  const float ccf = static_cast<float>(cc);
  for_each_pixel(im, w, [&](float u, float v, float& depth, int32_t& code) {  // branch-free
    const float d0 = m.dir(0, u, v), d1 = m.dir(1, u, v), d2 = m.dir(2, u, v);
    const float a = d0 * d0 + d1 * d1 + d2 * d2;
    const float b = 2.0f * (d0 * ocf[0] + d1 * ocf[1] + d2 * ocf[2]);
    const float disc = b * b - 4.0f * a * ccf;
    // (disc < 0 is no hit, whatever t; fabs rather than max(disc, 0): GCC 12 vectorises it)
    const float t = (-b - std::sqrt(std::fabs(disc))) / (2.0f * a);
    const float cur = depth;
    const int32_t hit = mask(disc >= 0) & mask(t > kEps) & mask(t < cur);
    depth = hit ? t : cur;
    code = (code & ~hit) | (face_code & hit);
  });
}

}  // namespace

extern "C" {

int sar_raycast_version() { return 3; }

int sar_lut2(int64_t n, const uint8_t* a, const uint8_t* b, const uint8_t* table, uint8_t* out) {
  if (n < 0 || a == nullptr || b == nullptr || table == nullptr || out == nullptr) return -1;
  for (int64_t i = 0; i < n; ++i) out[i] = table[(static_cast<unsigned>(a[i]) << 8) | b[i]];
  return 0;
}

int sar_raycast(int width, int height, double fx, double fy, double cx, double cy,
                const double* origin, const double* rot, int mode, const double* room_size,
                int n_boxes, const double* box_centres, const double* box_rots,
                const double* box_halves, const int32_t* box_codes, int n_spheres,
                const double* sphere_centres, const double* sphere_radii,
                const int32_t* sphere_codes, float* depth, int32_t* code) {
  if (width <= 0 || height <= 0 || !(fx > 0) || !(fy > 0) || origin == nullptr || rot == nullptr ||
      depth == nullptr || code == nullptr || n_boxes < 0 || n_spheres < 0 ||
      (mode == SAR_RAYCAST_ROOM && room_size == nullptr) ||
      (mode != SAR_RAYCAST_EMPTY && mode != SAR_RAYCAST_ROOM && mode != SAR_RAYCAST_FLOOR) ||
      (n_boxes > 0 && (box_centres == nullptr || box_rots == nullptr || box_halves == nullptr ||
                       box_codes == nullptr)) ||
      (n_spheres > 0 &&
       (sphere_centres == nullptr || sphere_radii == nullptr || sphere_codes == nullptr))) {
    return -1;
  }
  Image im{width, height, fx, fy, cx, cy, std::vector<float>(width), std::vector<float>(height),
           depth, code};
  for (int c = 0; c < width; ++c) im.u[c] = static_cast<float>((c - cx) / fx);
  for (int r = 0; r < height; ++r) im.v[r] = static_cast<float>((r - cy) / fy);
  const Mat3f m(rot);
  const size_t n = static_cast<size_t>(width) * height;
  if (mode == SAR_RAYCAST_ROOM) {
    room(im, m, origin, room_size);
  } else {
    std::fill(depth, depth + n, kInf);
    std::fill(code, code + n, 0);
    if (mode == SAR_RAYCAST_FLOOR) floor_plane(im, m, origin);
  }
  for (int k = 0; k < n_boxes; ++k) {
    Window w{};
    if (box_window(im, origin, rot, box_centres + 3 * k, box_rots + 9 * k, box_halves + 3 * k,
                   &w)) {
      box(im, origin, rot, box_centres + 3 * k, box_rots + 9 * k, box_halves + 3 * k, box_codes[k],
          w);
    }
  }
  for (int k = 0; k < n_spheres; ++k) {
    Window w{};
    if (sphere_window(im, origin, rot, sphere_centres + 3 * k, sphere_radii[k], &w)) {
      sphere(im, m, origin, sphere_centres + 3 * k, sphere_radii[k], sphere_codes[k], w);
    }
  }
  return 0;
}

}  // extern "C"
