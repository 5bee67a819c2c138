// Costmaps for the planner's tests, inflated by the costmap's own code
// (sar_mapping_core) with the Rover's parameters: 10 cm cells, inscribed radius
// 0.15 m, inflation radius 0.55 m, k 10/m.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "sar_mapping/costmap.h"
#include "sar_mapping/grid.h"
#include "sar_planning/costmap_view.h"

namespace sar::planning::testing {

constexpr double kRes = 0.1;
constexpr double kInscribed = 0.15;

// A map of w x h cells (10 cm, origin 0, 0): `occupied(x, y)` true at a cell
// centre is an obstacle; `unknown(x, y)` true is unknown; everything else free.
// Inflated as the global costmap.
inline CostmapView inflatedMap(int w, int h, const std::function<bool(double, double)>& occupied,
                               const std::function<bool(double, double)>& unknown = nullptr) {
  mapping::Grid2D grid = mapping::Grid2D::withOrigin(kRes, 0, 0, w, h, mapping::kFree);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double px = (x + 0.5) * kRes, py = (y + 0.5) * kRes;
      if (occupied(px, py))
        grid.set(x, y, mapping::kOccupied);
      else if (unknown && unknown(px, py))
        grid.set(x, y, mapping::kUnknown);
    }
  costmap::CostmapConfig cfg;
  cfg.inflation = {kInscribed, 0.55, 10.0};
  costmap::Costmap cm(cfg);
  cm.resize(kRes, 0, 0, w, h);
  cm.setObstacles(grid);
  cm.update();
  return CostmapView(kRes, 0, 0, w, h, cm.toOccupancyGrid());
}

// The distance [m] from (x, y) to the nearest lethal cell's centre, by brute
// force.
inline double lethalClearance(const CostmapView& m, double x, double y) {
  double best = std::numeric_limits<double>::infinity();
  for (int cy = 0; cy < m.height(); ++cy)
    for (int cx = 0; cx < m.width(); ++cx)
      if (m.value(cx, cy) == kLethalValue) {
        double px, py;
        m.cellCenter({cx, cy}, &px, &py);
        best = std::min(best, std::hypot(px - x, py - y));
      }
  return best;
}

}  // namespace sar::planning::testing
