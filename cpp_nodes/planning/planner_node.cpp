// planner: plans paths on a costmap (TR 5.3.1 for the Rover, OMPL in SE(2);
// TR 6.7 for the UAV, grid A*). Service ~make_plan (sar_msgs/PlanPath), latest
// plan on ~plan (nav_msgs/Path). Run in the agent's namespace, e.g.
// `__ns:=/rover1 __name:=planner`.
#include <ros/ros.h>

#include <cstring>
#include <iostream>

#include "adapter/planner_params.h"
#include "adapter/planner_ros.h"
#include "sar_common/ros_params.h"

int main(int argc, char** argv) {
  namespace pr = sar::planning_ros;
  if (argc > 1 && std::strcmp(argv[1], "--print-param-schema") == 0) {
    sar::common::ParamSchema::fromYamlFile(pr::schemaPath()).writeJson(std::cout);
    return 0;
  }
  ros::init(argc, argv, "planner");
  ros::NodeHandle nh, pnh("~");
  pr::PlannerNodeParams params;
  try {
    std::string agent = ros::this_node::getNamespace();
    agent.erase(0, agent.find_first_not_of('/'));
    params = pr::plannerFromValues(sar::common::readNodeParams(pr::schemaPath()), agent);
  } catch (const sar::common::ParamError& e) {
    return sar::common::reportBadParams(e);
  }
  sar::planning::seedRandom(static_cast<unsigned>(params.seed));
  pr::PlannerRos planner(nh, pnh, std::move(params));
  ros::spin();
  return 0;
}
