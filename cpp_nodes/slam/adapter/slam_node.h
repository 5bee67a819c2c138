// The SLAM as a ROS node: scans in, TF odom -> base (or map -> base when another source owns
// map -> odom), map -> odom and the map out. All the work is in sar_slam_core.
#pragma once

#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <map>
#include <memory>
#include <string>

#include "adapter/slam_params.h"
#include "sar_slam/slam.h"

namespace sar::slam_ros {

class SlamNode {
 public:
  SlamNode(ros::NodeHandle& nh, const SlamNodeParams& params);
  ~SlamNode();  // logs the scan counts

 private:
  std::string counts() const;
  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void onMapTimer(const ros::TimerEvent&);
  void onTfTimer(const ros::TimerEvent&);
  bool lookup(const std::string& target, const std::string& source, const ros::Time& stamp,
              geometry_msgs::TransformStamped* out);

  SlamNodeParams params_;
  bool owns_map_to_odom_;
  slam::Slam slam_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Subscriber scan_sub_;
  ros::Publisher map_pub_;
  ros::Timer map_timer_, tf_timer_;
  std::map<std::string, Eigen::Isometry3d> mounts_;
  bool have_map_to_odom_ = false;
  int published_revision_ = -1;
  // scans received, gaps in their sequence numbers (dropped before the callback: the queue was
  // full), and those left out for want of TF; logged with each map
  long scans_in_ = 0, scans_dropped_ = 0, scans_no_tf_ = 0;
  uint32_t last_seq_ = 0;
};

}  // namespace sar::slam_ros
