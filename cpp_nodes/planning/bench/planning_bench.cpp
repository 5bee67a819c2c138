// Planning benchmark on a map_server map (a shipped world rasterised by
// tests/bench/planning.py): the map inflated into a global costmap by the
// costmap node's own code and schema (kind global, 10 cm as the rover profile),
// seeded start/goal pairs in free space reachable from each other, each planned
// by the grid A* (cost weight 0: the shortest 8-connected path, the reference
// optimum) and by each planner variant given; plus goals that must be adjusted
// (on obstacles) and goals that must fail (unknown space beyond the tolerance,
// a walled-in pocket). Prints JSON with the per-pair figures; the Python side
// computes the statistics.
//   planning_bench MAP.yaml PAIRS SEED VARIANT...   VARIANT =
//   ompl_planner:attempts:budget_s
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "adapter/mapping_params.h"
#include "adapter/planner_params.h"
#include "sar_mapping/costmap.h"
#include "sar_mapping/map_io.h"
#include "sar_planning/grid_astar.h"
#include "sar_planning/planner.h"

namespace sp = sar::planning;

namespace {

using Clock = std::chrono::steady_clock;

sp::CostmapView inflate(const sar::mapping::Grid2D& g, double* ms) {
  const auto cp = sar::mapping_ros::costmapFromValues(
      sar::common::ParamSchema::fromYamlFile(sar::mapping_ros::schemaPath("costmap"))
          .resolve({{"kind", "global"}, {"resolution_m", 0.1}}),
      "rover1");
  sar::costmap::Costmap cm(cp.costmap);
  const double res = cp.resolution_m;
  const int w = static_cast<int>(std::ceil(g.width() * g.resolution() / res - 1e-9));
  const int h = static_cast<int>(std::ceil(g.height() * g.resolution() / res - 1e-9));
  const auto t0 = Clock::now();
  cm.resize(res, g.originX(), g.originY(), w, h);
  cm.setObstacles(g);
  cm.update();
  sp::CostmapView v(res, g.originX(), g.originY(), w, h, cm.toOccupancyGrid());
  *ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return v;
}

// Distance [m] from (x, y) to the nearest lethal cell centre, searched up to
// `cap` (then cap).
double clearance(const sp::CostmapView& m, double x, double y, double cap) {
  sp::Cell c;
  if (!m.worldToCell(x, y, &c)) return 0;
  const int n = static_cast<int>(std::ceil(cap / m.resolution())) + 1;
  double best = cap;
  for (int cy = c.y - n; cy <= c.y + n; ++cy)
    for (int cx = c.x - n; cx <= c.x + n; ++cx) {
      if (!m.contains(cx, cy) || m.value(cx, cy) != sp::kLethalValue) continue;
      double px, py;
      m.cellCenter({cx, cy}, &px, &py);
      best = std::min(best, std::hypot(px - x, py - y));
    }
  return best;
}

double pathClearance(const sp::CostmapView& m, const std::vector<sp::Pose2>& p) {
  double best = 1.0;
  for (size_t i = 0; i + 1 < p.size(); ++i) {
    const double len = std::hypot(p[i + 1].x - p[i].x, p[i + 1].y - p[i].y);
    const int n = std::max(1, static_cast<int>(std::ceil(len / 0.01)));
    for (int k = 0; k <= n; ++k) {
      const double s = static_cast<double>(k) / n;
      best = std::min(best, clearance(m, p[i].x + s * (p[i + 1].x - p[i].x),
                                      p[i].y + s * (p[i + 1].y - p[i].y), 1.0));
    }
  }
  return best;
}

template <typename T>
std::string list(const std::vector<T>& v) {
  std::ostringstream o;
  o.precision(6);
  o << "[";
  for (size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
  o << "]";
  return o.str();
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

struct Variant {
  std::string name, planner;
  int attempts = 1;
  double budget_s = 0.05;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::cerr << "usage: planning_bench MAP.yaml PAIRS SEED VARIANT...\n";
    return 2;
  }
  const std::string map_yaml = argv[1];
  const int pairs = std::stoi(argv[2]);
  const unsigned seed = static_cast<unsigned>(std::stoul(argv[3]));
  std::vector<Variant> variants;
  for (int i = 4; i < argc; ++i) {
    Variant v;
    v.name = argv[i];
    std::string s = argv[i];
    const auto a = s.find(':'), b = s.find(':', a + 1);
    v.planner = s.substr(0, a);
    v.attempts = std::stoi(s.substr(a + 1, b - a - 1));
    v.budget_s = std::stod(s.substr(b + 1));
    variants.push_back(v);
  }
  sp::seedRandom(seed);
  const auto node = sar::planning_ros::plannerFromValues(
      sar::common::ParamSchema::fromYamlFile(sar::planning_ros::schemaPath()).resolve({}),
      "rover1");
  const sp::Traversability trav = node.planner.traversability;

  sar::mapping::Grid2D grid = sar::mapping::loadMapServer(map_yaml);
  double inflate_ms = 0;
  const sp::CostmapView map = inflate(grid, &inflate_ms);
  auto t0 = Clock::now();
  sp::CostmapView copy = map;
  sp::Planner probe(node.planner);
  probe.setCostmap(copy);
  const double set_costmap_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  // Seeded pairs: uniform points in the costmap that are valid, 1 m or more
  // apart, connected.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(map.originX(),
                                            map.originX() + map.width() * map.resolution());
  std::uniform_real_distribution<double> uy(map.originY(),
                                            map.originY() + map.height() * map.resolution());
  std::uniform_real_distribution<double> uyaw(-M_PI, M_PI);
  struct Pair {
    sp::Pose2 s, g;
  };
  std::vector<Pair> reachable;
  while (static_cast<int>(reachable.size()) < pairs) {
    Pair p{{ux(rng), uy(rng), uyaw(rng)}, {ux(rng), uy(rng), uyaw(rng)}};
    if (!sp::pointValid(map, p.s.x, p.s.y, trav) || !sp::pointValid(map, p.g.x, p.g.y, trav))
      continue;
    if (std::hypot(p.g.x - p.s.x, p.g.y - p.s.y) < 1.0) continue;
    sp::Cell sc, gc;
    map.worldToCell(p.s.x, p.s.y, &sc);
    map.worldToCell(p.g.x, p.g.y, &gc);
    if (!sp::reachableMask(map, sc, trav)[map.index(gc.x, gc.y)]) continue;
    reachable.push_back(p);
  }

  std::ostringstream out;
  out << "{\"map\": " << quoted(map_yaml) << ", \"width\": " << map.width()
      << ", \"height\": " << map.height() << ", \"inflate_ms\": " << inflate_ms
      << ", \"set_costmap_ms\": " << set_costmap_ms
      << ", \"inscribed_radius_m\": " << trav.inscribed_radius_m << ", \"pairs\": " << pairs;
  // The reference: shortest 8-connected path.
  std::vector<double> astar_len, astar_ms;
  for (const Pair& p : reachable) {
    sp::Cell sc, gc;
    map.worldToCell(p.s.x, p.s.y, &sc);
    map.worldToCell(p.g.x, p.g.y, &gc);
    const auto t = Clock::now();
    const auto a = sp::gridAstar(map, sc, gc, trav, 0.0);
    astar_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t).count());
    double x0, y0, x1, y1;
    map.cellCenter(sc, &x0, &y0);
    map.cellCenter(gc, &x1, &y1);
    // start and goal points joined to their cells' centres
    astar_len.push_back(a.found ? a.length_m + std::hypot(p.s.x - x0, p.s.y - y0) +
                                      std::hypot(p.g.x - x1, p.g.y - y1)
                                : -1.0);
  }
  out << ", \"astar_length_m\": " << list(astar_len) << ", \"astar_ms\": " << list(astar_ms);
  // The node's A* mode (with its cost weight), timed through the planner.
  {
    sp::Planner pl(node.planner);
    pl.setCostmap(map);
    std::vector<double> ms, len;
    std::vector<int> ok;
    for (const Pair& p : reachable) {
      sp::PlanRequest req;
      req.start = p.s;
      req.goal = p.g;
      req.algorithm = sp::Algorithm::kAstar;
      const auto r = pl.plan(req);
      ms.push_back(r.plan_time_ms);
      ok.push_back(r.success());
      len.push_back(r.length_m);
    }
    out << ", \"astar_node\": {\"ms\": " << list(ms) << ", \"ok\": " << list(ok)
        << ", \"length_m\": " << list(len) << "}";
  }
  out << ", \"variants\": {";
  for (size_t vi = 0; vi < variants.size(); ++vi) {
    const Variant& v = variants[vi];
    sp::PlannerConfig cfg = node.planner;
    cfg.ompl_planner = v.planner;
    cfg.ompl_attempts = v.attempts;
    cfg.time_budget_s = v.budget_s;
    sp::Planner pl(cfg);
    pl.setCostmap(map);
    std::vector<double> ms, len, clr;
    std::vector<int> ok, los;
    std::vector<std::string> msg;
    for (const Pair& p : reachable) {
      sp::PlanRequest req;
      req.start = p.s;
      req.goal = p.g;
      const auto r = pl.plan(req);
      ms.push_back(r.plan_time_ms);
      ok.push_back(r.success());
      los.push_back(r.line_of_sight);
      len.push_back(r.length_m);
      clr.push_back(r.success() ? pathClearance(map, r.path) : -1.0);
      if (!r.success()) msg.push_back(quoted(r.message));
    }
    out << (vi ? ", " : "") << quoted(v.name) << ": {\"ms\": " << list(ms)
        << ", \"ok\": " << list(ok) << ", \"length_m\": " << list(len)
        << ", \"clearance_m\": " << list(clr) << ", \"line_of_sight\": " << list(los)
        << ", \"failures\": " << list(msg) << "}";
  }
  out << "}";

  // Goals that must move (on an obstacle within the tolerance) or fail: unknown
  // space beyond the tolerance outside the mapped area, and a pocket walled in
  // on a copy of the map.
  sp::Planner pl(node.planner);
  pl.setCostmap(map);
  std::vector<std::string> adjusted, refused;
  int tries = 0;
  while (adjusted.size() < 10 && ++tries < 100000) {
    const sp::Pose2 g{ux(rng), uy(rng), 0};
    sp::Cell c;
    map.worldToCell(g.x, g.y, &c);
    if (map.value(c.x, c.y) != sp::kLethalValue || map.lethalDistance(c.x, c.y) > 0) continue;
    const Pair& p = reachable[adjusted.size() % reachable.size()];
    sp::PlanRequest req;
    req.start = p.s;
    req.goal = g;
    const auto r = pl.plan(req);
    std::ostringstream e;
    e << "{\"ok\": " << r.success() << ", \"adjusted\": " << r.goal_adjusted
      << ", \"moved_m\": " << std::hypot(r.goal.x - g.x, r.goal.y - g.y)
      << ", \"clearance_m\": " << (r.success() ? pathClearance(map, r.path) : -1.0)
      << ", \"message\": " << quoted(r.message) << "}";
    adjusted.push_back(e.str());
  }
  for (int i = 0; i < 5; ++i) {  // unknown, 0.8 m outside the costmap's known area
    const Pair& p = reachable[i % reachable.size()];
    sp::PlanRequest req;
    req.start = p.s;
    req.goal = {map.originX() + 0.05, map.originY() + 0.05 + i * 0.5, 0};
    const auto r = pl.plan(req);
    refused.push_back("{\"ok\": " + std::to_string(r.success()) +
                      ", \"kind\": \"unknown\", \"message\": " + quoted(r.message) + "}");
  }
  // A 1.2 m square ring wall (one map cell thick) around a free spot; goals
  // inside it.
  for (int found = 0, t = 0; found < 5 && t < 20000; ++t) {
    const double cx = ux(rng), cy = uy(rng);
    bool clear = true;
    for (double dx = -0.9; clear && dx <= 0.9; dx += 0.05)
      for (double dy = -0.9; clear && dy <= 0.9; dy += 0.05)
        clear = sp::pointValid(map, cx + dx, cy + dy, trav);
    if (!clear) continue;
    sar::mapping::Grid2D walled = grid;
    for (double s = -0.6; s <= 0.6 + 1e-9; s += 0.025)
      for (const auto& [x, y] : {std::pair{cx + s, cy - 0.6},
                                 {cx + s, cy + 0.6},
                                 {cx - 0.6, cy + s},
                                 {cx + 0.6, cy + s}}) {
        int gx, gy;
        if (walled.worldToCell(x, y, &gx, &gy)) walled.set(gx, gy, sar::mapping::kOccupied);
      }
    double ms;
    sp::Planner pocket(node.planner);
    pocket.setCostmap(inflate(walled, &ms));
    for (const Pair& p : reachable) {
      if (std::abs(p.s.x - cx) < 1.0 && std::abs(p.s.y - cy) < 1.0) continue;
      sp::PlanRequest req;
      req.start = p.s;
      req.goal = {cx, cy, 0};
      const auto r = pocket.plan(req);
      refused.push_back("{\"ok\": " + std::to_string(r.success()) +
                        ", \"kind\": \"pocket\", \"message\": " + quoted(r.message) + "}");
      break;
    }
    ++found;
  }
  out << ", \"adjusted\": " << list(adjusted) << ", \"refused\": " << list(refused) << "}";
  std::cout << out.str() << std::endl;
  return 0;
}
