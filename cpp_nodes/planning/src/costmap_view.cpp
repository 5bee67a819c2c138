#include "sar_planning/costmap_view.h"

#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include "sar_mapping/costmap.h"

namespace sar::planning {

CostmapView::CostmapView(double resolution_m, double origin_x_m, double origin_y_m, int width,
                         int height, std::vector<int8_t> data)
    : res_(resolution_m),
      ox_(origin_x_m),
      oy_(origin_y_m),
      w_(width),
      h_(height),
      data_(std::move(data)) {
  if (!(res_ > 0) || w_ < 0 || h_ < 0 ||
      data_.size() != static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_))
    throw std::invalid_argument("costmap: resolution must be > 0 and data width * height values");
  std::vector<uint8_t> lethal(data_.size());
  for (std::size_t i = 0; i < data_.size(); ++i) lethal[i] = data_[i] >= kLethalValue ? 1 : 0;
  lethal_dist_m_ = costmap::squaredDistanceTransform(lethal, w_, h_);
  for (double& d : lethal_dist_m_) d = std::sqrt(d) * res_;  // sqrt(inf) = inf
}

bool CostmapView::worldToCell(double x, double y, Cell* c) const {
  const double fx = std::floor((x - ox_) / res_), fy = std::floor((y - oy_) / res_);
  if (!(fx >= 0 && fy >= 0 && fx < w_ && fy < h_)) return false;  // also NaN
  c->x = static_cast<int>(fx);
  c->y = static_cast<int>(fy);
  return true;
}

bool cellFree(const CostmapView& map, int cx, int cy, const Traversability& t) {
  const int8_t v = map.value(cx, cy);
  if (v < 0) {
    if (!t.allow_unknown) return false;
  } else if (v >= kInscribedValue) {
    return false;
  }
  return map.lethalDistance(cx, cy) >= t.inscribed_radius_m;
}

bool pointValid(const CostmapView& map, double x, double y, const Traversability& t) {
  Cell c;
  if (!map.worldToCell(x, y, &c)) return false;
  const int8_t v = map.value(c.x, c.y);
  if (v < 0 ? !t.allow_unknown : v >= kInscribedValue) return false;
  if (t.inscribed_radius_m <= 0) return true;
  double cx, cy;
  map.cellCenter(c, &cx, &cy);
  // Triangle inequality: the nearest lethal centre is at least d(centre) - |p -
  // centre| away.
  return map.lethalDistance(c.x, c.y) - std::hypot(x - cx, y - cy) >= t.inscribed_radius_m;
}

bool segmentValid(const CostmapView& map, double x0, double y0, double x1, double y1, double step_m,
                  const Traversability& t) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = std::max(1, static_cast<int>(std::ceil(len / step_m)));
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    if (!pointValid(map, x0 + s * (x1 - x0), y0 + s * (y1 - y0), t)) return false;
  }
  return true;
}

std::vector<uint8_t> reachableMask(const CostmapView& map, const Cell& start,
                                   const Traversability& t) {
  std::vector<uint8_t> mask;
  if (!map.contains(start.x, start.y) || !cellFree(map, start.x, start.y, t)) return mask;
  mask.assign(map.data().size(), 0);
  const int w = map.width(), h = map.height();
  // 0 = unvisited, 1 = reached, 2 = tested and not free
  std::vector<uint8_t> state(mask.size(), 0);
  auto freeAt = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= w || y >= h) return false;
    uint8_t& s = state[map.index(x, y)];
    if (s == 0) s = cellFree(map, x, y, t) ? 3 : 2;  // 3 = free, not yet reached
    return s != 2;
  };
  std::deque<Cell> queue{start};
  freeAt(start.x, start.y);
  state[map.index(start.x, start.y)] = 1;
  while (!queue.empty()) {
    const Cell c = queue.front();
    queue.pop_front();
    mask[map.index(c.x, c.y)] = 1;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = c.x + dx, ny = c.y + dy;
        if (!freeAt(nx, ny)) continue;
        if (dx != 0 && dy != 0 && (!freeAt(c.x + dx, c.y) || !freeAt(c.x, c.y + dy))) continue;
        uint8_t& s = state[map.index(nx, ny)];
        if (s == 1) continue;
        s = 1;
        queue.push_back({nx, ny});
      }
    }
  }
  return mask;
}

}  // namespace sar::planning
