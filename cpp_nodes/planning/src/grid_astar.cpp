#include "sar_planning/grid_astar.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace sar::planning {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;

double octile(const Cell& a, const Cell& b) {
  const double dx = std::abs(a.x - b.x), dy = std::abs(a.y - b.y);
  return std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy);
}

}  // namespace

AstarResult gridAstar(const CostmapView& map, const Cell& start, const Cell& goal,
                      const Traversability& t, double cost_weight, double edge_check_step_m) {
  AstarResult r;
  if (!map.contains(start.x, start.y) || !map.contains(goal.x, goal.y)) return r;
  if (!cellFree(map, start.x, start.y, t) || !cellFree(map, goal.x, goal.y, t)) return r;
  const int w = map.width(), h = map.height();
  const std::size_t n = map.data().size();
  const double res = map.resolution();
  std::vector<double> g(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<uint8_t> closed(n, 0), free_state(n, 0);  // free_state: 0 untested, 1 free, 2 not
  auto freeAt = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= w || y >= h) return false;
    uint8_t& s = free_state[map.index(x, y)];
    if (s == 0) s = cellFree(map, x, y, t) ? 1 : 2;
    return s == 1;
  };
  using Entry = std::pair<double, int>;  // f, index
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const int si = static_cast<int>(map.index(start.x, start.y));
  const int gi = static_cast<int>(map.index(goal.x, goal.y));
  g[si] = 0;
  open.push({octile(start, goal) * res, si});
  while (!open.empty()) {
    const int ci = open.top().second;
    open.pop();
    if (closed[ci]) continue;
    closed[ci] = 1;
    ++r.expanded;
    if (ci == gi) break;
    const Cell c{ci % w, ci / w};
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = c.x + dx, ny = c.y + dy;
        if (!freeAt(nx, ny)) continue;
        const bool diagonal = dx != 0 && dy != 0;
        if (diagonal && (!freeAt(c.x + dx, c.y) || !freeAt(c.x, c.y + dy))) continue;
        const int ni = static_cast<int>(map.index(nx, ny));
        if (closed[ni]) continue;
        if (edge_check_step_m > 0) {
          double x0, y0, x1, y1;
          map.cellCenter(c, &x0, &y0);
          map.cellCenter({nx, ny}, &x1, &y1);
          if (!segmentValid(map, x0, y0, x1, y1, edge_check_step_m, t)) continue;
        }
        const int8_t v = map.value(nx, ny);
        const double step = (diagonal ? kSqrt2 : 1.0) * res;
        const double cost =
            step *
            (1.0 + cost_weight * (v > 0 ? static_cast<double>(v) / kMaxInflationValue : 0.0));
        const double ng = g[ci] + cost;
        if (ng < g[ni]) {
          g[ni] = ng;
          parent[ni] = ci;
          open.push({ng + octile({nx, ny}, goal) * res, ni});
        }
      }
    }
  }
  if (!closed[gi]) return r;
  r.found = true;
  r.cost = g[gi];
  for (int i = gi; i != -1; i = parent[i]) r.cells.push_back({i % w, i / w});
  std::reverse(r.cells.begin(), r.cells.end());
  for (std::size_t i = 1; i < r.cells.size(); ++i)
    r.length_m +=
        std::hypot(r.cells[i].x - r.cells[i - 1].x, r.cells[i].y - r.cells[i - 1].y) * res;
  return r;
}

}  // namespace sar::planning
