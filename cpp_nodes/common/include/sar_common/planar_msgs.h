// Planar poses in ROS messages: the yaw of a quaternion, the quaternion of a yaw, and the
// transform of a planar pose. Header only; the ROS side of sar_common (with ros_params.h and
// tf_wait.h), used by the nodes' adapters.
#pragma once

#include <geometry_msgs/Quaternion.h>
#include <geometry_msgs/TransformStamped.h>

#include <cmath>
#include <string>

namespace sar::common {

// The rotation about z of q (the yaw of ZYX Euler angles) [rad], in [-pi, pi].
inline double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

// The rotation by `yaw` [rad] about z.
inline geometry_msgs::Quaternion quaternionOfYaw(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

// parent_T_child of the planar pose (x, y, yaw), at `stamp`.
inline geometry_msgs::TransformStamped planarTransform(const std::string& parent,
                                                       const std::string& child,
                                                       const ros::Time& stamp, double x, double y,
                                                       double yaw) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = y;
  t.transform.rotation = quaternionOfYaw(yaw);
  return t;
}

}  // namespace sar::common
