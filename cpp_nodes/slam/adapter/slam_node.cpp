#include "adapter/slam_node.h"

#include "adapter/ros_conversions.h"
#include "sar_common/tf_wait.h"

namespace sar::slam_ros {

SlamNode::SlamNode(ros::NodeHandle& nh, const SlamNodeParams& params)
    : params_(params),
      owns_map_to_odom_(params.localization_source == "slam"),
      slam_(params.slam),
      tf_listener_(tf_buffer_) {
  map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>(params_.map_topic, 1, true);
  scan_sub_ = nh.subscribe(params_.scan_topic, 20, &SlamNode::onScan, this);
  map_timer_ =
      nh.createTimer(ros::Duration(params_.map_publish_period_s), &SlamNode::onMapTimer, this);
  if (owns_map_to_odom_) {
    // map -> odom between scans too, as slam_toolbox's transform_publish_period (50 Hz).
    tf_timer_ = nh.createTimer(ros::Duration(0.05), &SlamNode::onTfTimer, this);
  }
  ROS_INFO("slam: %s, scans %s, map %s",
           owns_map_to_odom_ ? "SLAM (publishes map -> odom)" : "mapping at the given map pose",
           params_.scan_topic.c_str(), params_.map_topic.c_str());
}

SlamNode::~SlamNode() { ROS_INFO("slam: at exit, %s", counts().c_str()); }

std::string SlamNode::counts() const {
  return std::to_string(slam_.keyframes().size()) + " keyframes; scans " +
         std::to_string(scans_in_) + " received, " + std::to_string(scans_dropped_) +
         " dropped before the node (sequence gaps), " + std::to_string(scans_no_tf_) +
         " without TF";
}

bool SlamNode::lookup(const std::string& target, const std::string& source, const ros::Time& stamp,
                      geometry_msgs::TransformStamped* out) {
  try {
    *out = common::lookupTransformWaiting(tf_buffer_, target, source, stamp,
                                          ros::Duration(params_.tf_timeout_s));
    return true;
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "slam: no TF %s -> %s at the scan's stamp: %s", target.c_str(),
                      source.c_str(), e.what());
    return false;
  }
}

void SlamNode::onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  if (scans_in_ > 0 && msg->header.seq > last_seq_ + 1)
    scans_dropped_ += msg->header.seq - last_seq_ - 1;
  last_seq_ = msg->header.seq;
  ++scans_in_;
  auto mount = mounts_.find(msg->header.frame_id);
  if (mount == mounts_.end()) {
    geometry_msgs::TransformStamped t;
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    if (msg->header.frame_id == params_.base_frame) {
      // mounted at the base
    } else if (lookup(params_.base_frame, msg->header.frame_id, ros::Time(0), &t)) {
      m = toIsometry(t.transform);
    } else {
      ROS_WARN("slam: scan frame %s not in TF; taken as mounted at %s",
               msg->header.frame_id.c_str(), params_.base_frame.c_str());
    }
    mount = mounts_.emplace(msg->header.frame_id, m).first;
  }
  const slam::ScanPoints scan =
      slam::toBasePoints(toRangeScan(*msg), mount->second, params_.map_max_range_m);
  geometry_msgs::TransformStamped t;
  if (owns_map_to_odom_) {
    if (!lookup(params_.odom_frame, params_.base_frame, msg->header.stamp, &t)) {
      ++scans_no_tf_;
      return;
    }
    slam_.addScan(msg->header.stamp.toSec(), toPose2(t.transform), scan);
    have_map_to_odom_ = true;
    geometry_msgs::TransformStamped out =
        toTransform(slam_.mapToOdom(), params_.map_frame, params_.odom_frame,
                    msg->header.stamp + ros::Duration(params_.transform_tolerance_s));
    tf_broadcaster_.sendTransform(out);
  } else {
    if (!lookup(params_.map_frame, params_.base_frame, msg->header.stamp, &t)) {
      ++scans_no_tf_;
      return;
    }
    const slam::Pose2 p = toPose2(t.transform);
    slam_.addScan(msg->header.stamp.toSec(), p, scan, p);
  }
}

void SlamNode::onTfTimer(const ros::TimerEvent&) {
  if (!have_map_to_odom_) return;
  tf_broadcaster_.sendTransform(
      toTransform(slam_.mapToOdom(), params_.map_frame, params_.odom_frame,
                  ros::Time::now() + ros::Duration(params_.transform_tolerance_s)));
}

void SlamNode::onMapTimer(const ros::TimerEvent&) {
  if (slam_.keyframes().empty() || slam_.revision() == published_revision_) return;
  published_revision_ = slam_.revision();
  map_pub_.publish(toMessage(slam_.buildMap(), params_.map_frame, ros::Time::now()));
  ROS_INFO_THROTTLE(10.0, "slam: %s", counts().c_str());
}

}  // namespace sar::slam_ros
