#include "adapter/ros_conversions.h"

#include <cmath>

#include "sar_common/planar_msgs.h"

namespace sar::slam_ros {

slam::RangeScan toRangeScan(const sensor_msgs::LaserScan& msg) {
  slam::RangeScan s;
  s.angle_min = msg.angle_min;
  s.angle_increment = msg.angle_increment;
  s.range_min = msg.range_min;
  s.range_max = msg.range_max;
  s.ranges = msg.ranges;
  return s;
}

slam::Pose2 toPose2(const geometry_msgs::Transform& t) {
  return {t.translation.x, t.translation.y, common::yawOf(t.rotation)};
}

Eigen::Isometry3d toIsometry(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  if (q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();
  out.linear() = q.normalized().toRotationMatrix();
  return out;
}

geometry_msgs::TransformStamped toTransform(const slam::Pose2& p, const std::string& parent,
                                            const std::string& child, const ros::Time& stamp) {
  return common::planarTransform(parent, child, stamp, p.x, p.y, p.theta);
}

nav_msgs::OccupancyGrid toMessage(const slam::OccupancyGrid& grid, const std::string& frame,
                                  const ros::Time& stamp) {
  nav_msgs::OccupancyGrid m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.info.map_load_time = stamp;
  m.info.resolution = static_cast<float>(grid.resolution());
  m.info.width = grid.width();
  m.info.height = grid.height();
  m.info.origin.position.x = grid.originX();
  m.info.origin.position.y = grid.originY();
  m.info.origin.orientation.w = 1.0;
  m.data = grid.toOccupancy();
  return m;
}

}  // namespace sar::slam_ros
