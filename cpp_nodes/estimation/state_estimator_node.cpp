// state_estimator (TR 5.2.2, robot_localization's dual EKF): wheel odometry twist + IMU yaw rate
// -> /rover1/odometry/filtered and TF odom -> base_link (continuous); with localization_source
// mocap also motion capture -> /rover1/odometry/map and TF map -> odom. One node runs both
// filters so that both see each measurement once and map <- odom is computed from the two at one
// stamp (sar_estimation/fusion.h holds the logic; docs/estimation.md). Every output is stamped by
// the measurements; ROS time only paces the statistics in the log. `--print-param-schema` prints
// the parameter schema as this node reads it, JSON.
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <string>

#include "sar_common/planar_msgs.h"
#include "sar_common/ros_params.h"
#include "sar_estimation/fusion.h"

namespace {

namespace se = sar::estimation;

std::string schemaPath() {
  return sar::common::packagePath("cpp_nodes/estimation/config/state_estimator.yaml");
}

geometry_msgs::TransformStamped transformOf(const std::string& parent, const std::string& child,
                                            const ros::Time& stamp, const se::Pose2& p) {
  return sar::common::planarTransform(parent, child, stamp, p.x, p.y, p.yaw);
}

// nav_msgs/Odometry of a planar pose with the (x, y, yaw) block of the covariance; the
// unestimated z, roll, pitch get a large variance.
nav_msgs::Odometry odometry(const std::string& frame, const std::string& child,
                            const ros::Time& stamp, const se::Pose2& pose, const se::Cov& cov,
                            double v, double w) {
  nav_msgs::Odometry msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = frame;
  msg.child_frame_id = child;
  msg.pose.pose.position.x = pose.x;
  msg.pose.pose.position.y = pose.y;
  msg.pose.pose.orientation = sar::common::quaternionOfYaw(pose.yaw);
  const int idx[3] = {0, 1, 5};  // x, y, yaw in the 6x6 (x y z roll pitch yaw)
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) msg.pose.covariance[idx[i] * 6 + idx[j]] = cov(i, j);
  msg.pose.covariance[14] = msg.pose.covariance[21] = msg.pose.covariance[28] = 1e6;
  msg.twist.covariance[0] = cov(se::kV, se::kV);
  msg.twist.covariance[35] = cov(se::kW, se::kW);
  msg.twist.covariance[7] = msg.twist.covariance[14] = msg.twist.covariance[21] =
      msg.twist.covariance[28] = 1e6;
  msg.twist.twist.linear.x = v;
  msg.twist.twist.angular.z = w;
  return msg;
}

class StateEstimatorNode {
 public:
  StateEstimatorNode(ros::NodeHandle& nh, const sar::common::ParamValues& p)
      : est_(se::configFromParams(p)),
        order_(p.getDouble("reorder_window_s")),
        map_frame_(p.getString("map_frame")),
        odom_frame_(p.getString("odom_frame")),
        base_frame_(p.getString("base_frame")),
        gyro_default_var_(std::pow(p.getDouble("gyro_default_std"), 2)),
        gate_reset_s_(p.getDouble("gate_reset_s")),
        stats_period_s_(p.getDouble("stats_period_s")) {
    const bool mocap = p.getString("localization_source") == "mocap";
    tf_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf", 10);
    filtered_pub_ = nh.advertise<nav_msgs::Odometry>(p.getString("filtered_topic"), 10);
    const std::string map_topic = p.getString("map_topic");
    if (mocap && !map_topic.empty()) map_pub_ = nh.advertise<nav_msgs::Odometry>(map_topic, 10);
    // ~0.1 s of each stream (50 Hz odometry, 100 Hz IMU and mocap): a backlog (a process starved
    // of CPU) is dropped at once instead of being fused a second late
    const auto hints = ros::TransportHints().tcpNoDelay();
    subs_.push_back(
        nh.subscribe(p.getString("odom_topic"), 5, &StateEstimatorNode::onOdom, this, hints));
    subs_.push_back(
        nh.subscribe(p.getString("imu_topic"), 10, &StateEstimatorNode::onImu, this, hints));
    if (mocap)
      subs_.push_back(
          nh.subscribe(p.getString("mocap_topic"), 10, &StateEstimatorNode::onMocap, this, hints));
    last_stats_ = ros::Time::now();
    const std::string inputs = p.getString("odom_topic") + " + " + p.getString("imu_topic") +
                               (mocap ? " + " + p.getString("mocap_topic") : "");
    ROS_INFO("state_estimator: %s; map -> odom owned by %s", inputs.c_str(),
             p.getString("localization_source").c_str());
  }

 private:
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
    const auto& c = msg->twist.covariance;
    fuse("odom", se::Measurement::twist(msg->header.stamp.toSec(), msg->twist.twist.linear.x,
                                        msg->twist.twist.angular.z, c[0], c[35]));
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& msg) {
    double var = msg->angular_velocity_covariance[8];
    if (!(var > 0.0)) var = gyro_default_var_;  // 0 = unknown, -1 = not provided
    fuse("imu", se::Measurement::gyro(msg->header.stamp.toSec(), msg->angular_velocity.z, var));
  }

  void onMocap(const nav_msgs::Odometry::ConstPtr& msg) {
    const auto& pp = msg->pose.pose.position;
    const auto& q = msg->pose.pose.orientation;
    if (!(std::isfinite(pp.x) && std::isfinite(pp.y) && std::isfinite(q.w)))
      return;  // a body the cameras do not see
    const auto& c = msg->pose.covariance;
    Eigen::Matrix3d cov;
    cov << c[0], c[1], c[5], c[6], c[7], c[11], c[30], c[31], c[35];
    fuse("mocap", se::Measurement::pose(msg->header.stamp.toSec(),
                                        {pp.x, pp.y, sar::common::yawOf(q)}, cov));
  }

  // Queues one measurement, fuses what StampOrder releases in stamp order and publishes the
  // newest output if one is due.
  void fuse(const std::string& stream, const se::Measurement& m) {
    order_.push(stream, m.stamp, m);
    int resets = 0;
    for (const se::Measurement& ready : order_.popReady())
      resets += est_.add(ready) == se::Outcome::kReset;
    if (resets)
      ROS_WARN(
          "state_estimator: motion capture disagreed with the map EKF for %g s: reset to the "
          "measured pose",
          gate_reset_s_);
    if (est_.outputDue()) {
      if (auto out = est_.output()) publish(*out);
    }
  }

  void publish(const se::Output& out) {
    // one far older than the last is a clock that went back (the filters start over): published;
    // a repeated stamp is not (tf2 warns of it and drops it)
    if (last_stamp_ - 1.0 < out.stamp && out.stamp <= last_stamp_) return;
    last_stamp_ = out.stamp;
    const ros::Time stamp(out.stamp);
    tf2_msgs::TFMessage tfs;
    tfs.transforms.push_back(transformOf(odom_frame_, base_frame_, stamp, out.odom_pose));
    if (out.map_odom)
      tfs.transforms.push_back(transformOf(map_frame_, odom_frame_, stamp, *out.map_odom));
    tf_pub_.publish(tfs);
    filtered_pub_.publish(
        odometry(odom_frame_, base_frame_, stamp, out.odom_pose, out.odom_cov, out.v, out.w));
    if (map_pub_ && out.map_pose)
      map_pub_.publish(
          odometry(map_frame_, base_frame_, stamp, *out.map_pose, out.map_cov, out.v, out.w));
    const ros::Time now = ros::Time::now();
    if (stats_period_s_ > 0 && (now - last_stats_).toSec() >= stats_period_s_) {
      last_stats_ = now;
      ROS_INFO("state_estimator: %s; gyro bias %+.5f rad/s", est_.stats().c_str(), est_.gyroBias());
    }
    if (est_.restarts() != restarts_) {
      restarts_ = est_.restarts();
      ROS_WARN("state_estimator: the clock went back: both filters started over");
    }
  }

  se::Estimator est_;
  se::StampOrder<se::Measurement> order_;
  std::string map_frame_, odom_frame_, base_frame_;
  double gyro_default_var_, gate_reset_s_, stats_period_s_;
  ros::Publisher tf_pub_, filtered_pub_, map_pub_;
  std::vector<ros::Subscriber> subs_;
  ros::Time last_stats_;
  double last_stamp_ = -std::numeric_limits<double>::infinity();
  int restarts_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--print-param-schema") == 0) {
    sar::common::ParamSchema::fromYamlFile(schemaPath()).writeJson(std::cout);
    return 0;
  }
  ros::init(argc, argv, "state_estimator");
  ros::NodeHandle nh;
  sar::common::ParamValues params;
  try {
    params = sar::common::readNodeParams(schemaPath());
  } catch (const sar::common::ParamError& e) {
    return sar::common::reportBadParams(e);
  }
  StateEstimatorNode node(nh, params);
  ros::spin();
  return 0;
}
