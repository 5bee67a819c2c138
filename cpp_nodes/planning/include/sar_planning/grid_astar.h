// 8-connected grid A* on a costmap (Hart, Nilsson, Raphael, "A formal basis for
// the heuristic determination of minimum cost paths", IEEE Trans. SSC 1968). A
// step between cell centres costs its length times (1 + cost_weight * v / 98),
// v the value of the cell entered (inflation 0..98, unknown 0); the octile
// distance is the heuristic (admissible and consistent, as every step costs at
// least its length). Diagonal steps never cut the corner of a blocked cell.
// With cost_weight 0 it gives the shortest 8-connected path: the reference
// optimum of the benchmark. With edge_check_step_m > 0 a step is also taken only if the segment
// between the centres is valid (segmentValid at that step), so that every point of the
// polyline keeps the clearance bound, not only the cell centres. No ROS here.
#pragma once

#include <cstddef>
#include <vector>

#include "sar_planning/costmap_view.h"

namespace sar::planning {

struct AstarResult {
  bool found = false;
  std::vector<Cell> cells;  // start to goal
  double length_m = 0;      // of the polyline through the cell centres
  double cost = 0;          // the objective above [m]
  std::size_t expanded = 0;
};

AstarResult gridAstar(const CostmapView& map, const Cell& start, const Cell& goal,
                      const Traversability& t, double cost_weight, double edge_check_step_m = 0.0);

}  // namespace sar::planning
