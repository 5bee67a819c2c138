#include "adapter/planner_params.h"

#include "sar_common/ros_params.h"

namespace sar::planning_ros {

std::string schemaPath() { return common::packagePath("cpp_nodes/planning/config/planner.yaml"); }

PlannerNodeParams plannerFromValues(const common::ParamValues& v,
                                    const std::string& namespace_agent) {
  PlannerNodeParams p;
  p.costmap_topic = v.getString("costmap_topic");
  p.map_frame = v.getString("map_frame");
  p.base_frame = v.getString("base_frame");
  if (p.base_frame.empty())
    p.base_frame = namespace_agent.empty() ? "base_link" : namespace_agent + "/base_link";
  p.default_algorithm =
      v.getString("planner") == "astar" ? planning::Algorithm::kAstar : planning::Algorithm::kOmpl;
  planning::PlannerConfig& c = p.planner;
  c.ompl_planner = v.getString("ompl_planner");
  c.ompl_attempts = v.getInt("ompl_attempts");
  c.time_budget_s = v.getDouble("time_budget_s");
  c.goal_tolerance_m = v.getDouble("goal_tolerance_m");
  c.start_tolerance_m = v.getDouble("start_tolerance_m");
  c.traversability.allow_unknown = v.getBool("allow_unknown");
  c.traversability.inscribed_radius_m = v.getDouble("inscribed_radius_m");
  c.clearance_weight = v.getDouble("clearance_weight");
  c.astar_cost_weight = v.getDouble("astar_cost_weight");
  c.smooth = v.getBool("smooth");
  c.heading_weight = v.getDouble("heading_weight");
  c.pose_spacing_m = v.getDouble("pose_spacing_m");
  p.tf_timeout_s = v.getDouble("tf_timeout_s");
  p.seed = v.getInt("seed");
  return p;
}

}  // namespace sar::planning_ros
