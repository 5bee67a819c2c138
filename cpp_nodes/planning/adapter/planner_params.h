// Parameters of the planner node: declared once, in config/planner.yaml,
// checked against that schema and mapped into structs at start-up. This file
// holds only the mapping.
#pragma once

#include <string>

#include "sar_common/param_schema.h"
#include "sar_planning/planner.h"

namespace sar::planning_ros {

struct PlannerNodeParams {
  std::string costmap_topic, map_frame, base_frame;
  planning::Algorithm default_algorithm = planning::Algorithm::kOmpl;
  planning::PlannerConfig planner;
  double tf_timeout_s = 0.2;
  int seed = 0;
};

// cpp_nodes/planning/config/planner.yaml in the source tree.
std::string schemaPath();

// `namespace_agent` (the node's namespace without '/') names the default base
// frame.
PlannerNodeParams plannerFromValues(const common::ParamValues& v,
                                    const std::string& namespace_agent);

}  // namespace sar::planning_ros
