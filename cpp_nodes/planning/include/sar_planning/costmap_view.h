// A read-only view of a costmap in nav_msgs/OccupancyGrid's conventions
// (row-major, cell (0, 0)'s corner at the origin, values 0..100, -1 unknown),
// with costmap_2d's publisher table: 0 free, 1..98 inflation (decaying with the
// distance to an obstacle), 99 inscribed (the robot's centre within the
// inscribed radius of an obstacle), 100 lethal. On construction it computes,
// for every cell, the distance between its centre and the nearest lethal cell's
// centre (an exact Euclidean distance transform), so that a point's clearance
// can be bounded, not only its cell's. No ROS here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sar::planning {

constexpr int8_t kUnknownValue = -1;
constexpr int8_t kInscribedValue = 99;
constexpr int8_t kLethalValue = 100;
constexpr int8_t kMaxInflationValue = 98;

struct Cell {
  int x = 0, y = 0;
  bool operator==(const Cell& o) const { return x == o.x && y == o.y; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

class CostmapView {
 public:
  CostmapView() = default;
  // `data` has width * height values; throws std::invalid_argument otherwise
  // (or resolution <= 0).
  CostmapView(double resolution_m, double origin_x_m, double origin_y_m, int width, int height,
              std::vector<int8_t> data);

  double resolution() const { return res_; }
  double originX() const { return ox_; }
  double originY() const { return oy_; }
  int width() const { return w_; }
  int height() const { return h_; }
  bool empty() const { return w_ == 0 || h_ == 0; }

  bool contains(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < w_ && cy < h_; }
  std::size_t index(int cx, int cy) const { return static_cast<std::size_t>(cy) * w_ + cx; }
  // The cell a world point lies in; false (and *c untouched) outside the
  // costmap.
  bool worldToCell(double x, double y, Cell* c) const;
  void cellCenter(const Cell& c, double* x, double* y) const {
    *x = ox_ + (c.x + 0.5) * res_;
    *y = oy_ + (c.y + 0.5) * res_;
  }
  int8_t value(int cx, int cy) const { return data_[index(cx, cy)]; }
  const std::vector<int8_t>& data() const { return data_; }
  // [m] from the cell's centre to the nearest lethal cell's centre; +inf if
  // there is none.
  double lethalDistance(int cx, int cy) const { return lethal_dist_m_[index(cx, cy)]; }

 private:
  double res_ = 0.1, ox_ = 0, oy_ = 0;
  int w_ = 0, h_ = 0;
  std::vector<int8_t> data_;
  std::vector<double> lethal_dist_m_;
};

// Where the robot's centre may be.
struct Traversability {
  bool allow_unknown = false;  // unknown cells (-1) count as free
  // [m] a point's distance to the nearest lethal cell's centre must be at least
  // this (bounded below by its cell centre's distance minus its offset from
  // that centre); 0 = cell test only.
  double inscribed_radius_m = 0.15;
};

// A cell whose value is below inscribed (or unknown, if allowed) and whose
// centre keeps the inscribed radius.
bool cellFree(const CostmapView& map, int cx, int cy, const Traversability& t);
// A point inside the costmap whose cell is free and whose clearance bound keeps
// the radius.
bool pointValid(const CostmapView& map, double x, double y, const Traversability& t);
// The segment (x0, y0) -> (x1, y1) sampled every `step_m` (and its end points)
// is valid.
bool segmentValid(const CostmapView& map, double x0, double y0, double x1, double y1, double step_m,
                  const Traversability& t);

// The cells 8-connected to `start` through free cells (a diagonal step needs
// both orthogonal neighbours free: no corner cutting), as a mask over the
// costmap; empty if start is not free.
std::vector<uint8_t> reachableMask(const CostmapView& map, const Cell& start,
                                   const Traversability& t);

}  // namespace sar::planning
