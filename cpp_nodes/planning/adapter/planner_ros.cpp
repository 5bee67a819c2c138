#include "adapter/planner_ros.h"

#include <tf2/exceptions.h>

#include <cmath>
#include <vector>

#include "sar_common/planar_msgs.h"
#include "sar_common/tf_wait.h"

namespace sar::planning_ros {

namespace {

using common::quaternionOfYaw;
using common::yawOf;

geometry_msgs::PoseStamped toPoseStamped(const planning::Pose2& p, const std_msgs::Header& h) {
  geometry_msgs::PoseStamped ps;
  ps.header = h;
  ps.pose.position.x = p.x;
  ps.pose.position.y = p.y;
  ps.pose.orientation = quaternionOfYaw(p.yaw);
  return ps;
}

}  // namespace

PlannerRos::PlannerRos(ros::NodeHandle& nh, ros::NodeHandle& pnh, PlannerNodeParams params)
    : p_(std::move(params)), planner_(p_.planner), frame_(p_.map_frame), tf_listener_(tf_) {
  plan_pub_ = pnh.advertise<nav_msgs::Path>("plan", 1, true);
  costmap_sub_ = nh.subscribe<nav_msgs::OccupancyGrid>(
      p_.costmap_topic, 1, [this](const nav_msgs::OccupancyGrid::ConstPtr& m) { onCostmap(m); });
  service_ = pnh.advertiseService("make_plan", &PlannerRos::onMakePlan, this);
}

void PlannerRos::onCostmap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  const auto& info = msg->info;
  if (std::abs(yawOf(info.origin.orientation)) > 1e-6)
    ROS_WARN_THROTTLE(10.0, "planner: costmap origin is rotated; the rotation is ignored");
  try {
    planner_.setCostmap(planning::CostmapView(info.resolution, info.origin.position.x,
                                              info.origin.position.y, static_cast<int>(info.width),
                                              static_cast<int>(info.height), msg->data));
  } catch (const std::invalid_argument& e) {
    ROS_WARN_THROTTLE(10.0, "planner: costmap refused: %s", e.what());
    return;
  }
  frame_ = msg->header.frame_id.empty() ? p_.map_frame : msg->header.frame_id;
}

bool PlannerRos::inCostmapFrame(const geometry_msgs::PoseStamped& in, bool robot_if_empty,
                                planning::Pose2* out, std::string* why) {
  std::string source = in.header.frame_id;
  double x = in.pose.position.x, y = in.pose.position.y, yaw = yawOf(in.pose.orientation);
  if (source.empty() && robot_if_empty) {
    source = p_.base_frame;
    x = y = yaw = 0;
  }
  if (source.empty() || source == frame_) {
    *out = {x, y, yaw};
    return true;
  }
  geometry_msgs::TransformStamped t;
  try {
    t = common::lookupTransformWaiting(tf_, frame_, source, ros::Time(0),
                                       ros::Duration(p_.tf_timeout_s));
  } catch (const tf2::TransformException& e) {
    *why = "no transform " + frame_ + " <- " + source + ": " + e.what();
    return false;
  }
  // Planar: the transform's yaw and translation (the frames are level).
  const double ty = yawOf(t.transform.rotation), c = std::cos(ty), s = std::sin(ty);
  *out = {t.transform.translation.x + c * x - s * y, t.transform.translation.y + s * x + c * y,
          std::remainder(yaw + ty, 2 * M_PI)};
  return true;
}

bool PlannerRos::onMakePlan(sar_msgs::PlanPath::Request& req, sar_msgs::PlanPath::Response& res) {
  planning::PlanRequest r;
  std::string why;
  std_msgs::Header header;
  header.frame_id = frame_;
  header.stamp = ros::Time::now();
  res.path.header = header;
  res.adjusted_goal.header = header;
  auto fail = [&](const std::string& msg) {
    res.success = false;
    res.message = msg;
    ROS_WARN("planner: %s", msg.c_str());
    return true;
  };
  if (req.planner.empty())
    r.algorithm = p_.default_algorithm;
  else if (req.planner == sar_msgs::PlanPath::Request::OMPL)
    r.algorithm = planning::Algorithm::kOmpl;
  else if (req.planner == sar_msgs::PlanPath::Request::ASTAR)
    r.algorithm = planning::Algorithm::kAstar;
  else
    return fail("bad request: planner '" + req.planner + "' is neither ompl nor astar");
  if (!inCostmapFrame(req.start, true, &r.start, &why)) return fail("bad request: start: " + why);
  if (!inCostmapFrame(req.goal, false, &r.goal, &why)) return fail("bad request: goal: " + why);
  const auto& q = req.goal.pose.orientation;
  r.goal_has_heading = !(q.x == 0 && q.y == 0 && q.z == 0 && q.w == 0);
  r.tolerance_m = req.tolerance_m;
  r.time_budget_s = req.time_budget_s;
  const planning::PlanResult out = planner_.plan(r);
  res.success = out.success();
  res.message = out.message;
  res.plan_time_ms = out.plan_time_ms;
  res.length_m = out.length_m;
  res.adjusted_goal = toPoseStamped(out.goal, header);
  if (!r.goal_has_heading && !out.path.empty())
    res.adjusted_goal.pose.orientation = quaternionOfYaw(out.path.back().yaw);
  if (!out.success()) {
    ROS_WARN("planner: %s", out.message.c_str());
    return true;
  }
  res.path.poses.reserve(out.path.size());
  for (const auto& p : out.path) res.path.poses.push_back(toPoseStamped(p, header));
  plan_pub_.publish(res.path);
  ROS_DEBUG("planner: %s, %.2f m in %.1f ms", out.message.c_str(), out.length_m, out.plan_time_ms);
  return true;
}

}  // namespace sar::planning_ros
