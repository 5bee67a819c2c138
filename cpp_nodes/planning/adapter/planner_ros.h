// The planner node's ROS side: the latest costmap (nav_msgs/OccupancyGrid) into
// the planning core, service ~make_plan (sar_msgs/PlanPath) with start and goal
// brought into the costmap's frame by TF (the robot's pose when the start has
// no frame_id), the latest plan on ~plan.
#pragma once

#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sar_msgs/PlanPath.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <string>

#include "adapter/planner_params.h"
#include "sar_planning/planner.h"

namespace sar::planning_ros {

class PlannerRos {
 public:
  PlannerRos(ros::NodeHandle& nh, ros::NodeHandle& pnh, PlannerNodeParams params);

 private:
  void onCostmap(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  bool onMakePlan(sar_msgs::PlanPath::Request& req, sar_msgs::PlanPath::Response& res);
  // The pose in the costmap's frame; an empty frame_id is the costmap's frame,
  // or with `robot_if_empty` the robot's pose from TF. False with the reason in
  // *why.
  bool inCostmapFrame(const geometry_msgs::PoseStamped& in, bool robot_if_empty,
                      planning::Pose2* out, std::string* why);

  PlannerNodeParams p_;
  planning::Planner planner_;
  std::string frame_;  // the costmap's
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener tf_listener_;
  ros::Subscriber costmap_sub_;
  ros::ServiceServer service_;
  ros::Publisher plan_pub_;
};

}  // namespace sar::planning_ros
