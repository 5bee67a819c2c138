// The planner: a start pose and a goal on a costmap -> a collision-free path of
// poses, with the goal moved out of obstacles and inflation when it may be, and
// a reason when it fails.
//
// Algorithms:
// - kOmpl: sampling-based planning in SE(2) with OMPL (Sucan, Moll, Kavraki,
// "The Open Motion
//   Planning Library", IEEE RAM 2012). The tracked Rover turns in place, so any
//   path of straight segments and rotations is drivable: a state is valid when
//   its position is (pointValid), the heading only orients it. Motions are
//   checked every quarter cell. The objective is OMPL's
//   MultiOptimizationObjective of the path length and the integral of the
//   costmap's cost (v / 98) along the path times clearance_weight; the solution
//   is simplified (PathSimplifier: reduceVertices, shortcutPath under that
//   objective) and smoothed with B-splines, re-checked.
//   ompl_planner grid_seed (the default) starts the simplification from the
//   checked, clearance-weighted grid A* path instead of a sampling planner's.
// - kAstar: the 8-connected grid A* (grid_astar.h), its cell path reduced to
// its corners. Headings along the path: each pose faces the next one; the last
// takes the goal's heading when it has one. No ROS here.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sar_planning/costmap_view.h"

namespace sar::planning {

enum class Algorithm { kOmpl, kAstar };

enum class Status {
  kOk,
  kNoCostmap,
  kStartOutside,
  kStartInObstacle,
  kGoalOutside,
  kGoalInObstacle,  // in an obstacle or inflation, with no reachable free cell
                    // within tolerance
  kGoalUnreachable,
  kTimeout,
  kBadRequest,
};
const char* statusName(Status s);

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

struct PlannerConfig {
  Traversability traversability;
  double goal_tolerance_m = 0.5;   // a goal in an obstacle/inflation may move this far
  double start_tolerance_m = 0.3;  // a start in inflation is left towards a free cell this near
  double time_budget_s = 0.05;
  double clearance_weight = 0.5;            // OMPL objective: length + w * integral of v/98 ds
  double astar_cost_weight = 1.0;           // A*: length * (1 + w v/98)
  std::string ompl_planner = "rrtconnect";  // see omplPlannerNames()
  int ompl_attempts = 1;               // independent solutions, the best kept (within the budget)
  bool smooth = true;                  // B-spline smoothing after simplification
  double heading_weight = 0.05;        // weight of SO(2) in the SE(2) distance [m/rad]
  double pose_spacing_m = 0.1;         // output poses at most this far apart (0 = corners only)
  double grid_seed_cost_weight = 1.0;  // "grid_seed": the A* path that OMPL simplifies
};

// OMPL planners by name: rrtconnect, rrtstar, informed_rrtstar, bitstar,
// prmstar, and grid_seed (no sampling planner: the grid A* path, simplified and
// smoothed by OMPL).
const std::vector<std::string>& omplPlannerNames();

struct PlanRequest {
  Pose2 start;
  Pose2 goal;
  bool goal_has_heading = false;
  Algorithm algorithm = Algorithm::kOmpl;
  double tolerance_m = -1;    // < 0: the config's
  double time_budget_s = -1;  // <= 0: the config's
};

struct PlanResult {
  Status status = Status::kNoCostmap;
  bool success() const { return status == Status::kOk; }
  std::string message;
  std::vector<Pose2> path;  // start to (adjusted) goal
  Pose2 goal;               // the goal planned to (moved when adjusted)
  bool goal_adjusted = false;
  bool start_escaped = false;  // the path first leaves inflation from an invalid start
  bool line_of_sight = false;  // the straight segment start-goal was valid (no search needed)
  double length_m = 0;
  double plan_time_ms = 0;
};

class Planner {
 public:
  explicit Planner(PlannerConfig cfg);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  void setCostmap(CostmapView map);
  const CostmapView& costmap() const { return map_; }
  const PlannerConfig& config() const { return cfg_; }
  PlanResult plan(const PlanRequest& req);

 private:
  struct Ompl;
  PlannerConfig cfg_;
  CostmapView map_;
  std::unique_ptr<Ompl> ompl_;
};

// Seeds OMPL's random numbers (reproducible plans); effective only before OMPL
// made its first random number generator, i.e. before the first Planner. 0
// leaves them random.
void seedRandom(unsigned seed);

// Length [m] of the positions' polyline.
double pathLength(const std::vector<Pose2>& path);

}  // namespace sar::planning
