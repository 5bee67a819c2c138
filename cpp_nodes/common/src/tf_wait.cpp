#include "sar_common/tf_wait.h"

#include <ros/init.h>

#include <algorithm>

namespace sar::common {

geometry_msgs::TransformStamped lookupTransformWaiting(
    const tf2::BufferCore& buffer, const std::string& target, const std::string& source,
    const ros::Time& stamp, const ros::Duration& timeout, const ros::WallDuration& stall) {
  // tf2_ros polls every tenth of the timeout, at most 10 ms of ROS time; wall time here, at most
  // 5 ms, which is 10 ms of ROS time at twice real time.
  const ros::WallDuration poll(std::clamp(timeout.toSec() / 10.0, 1e-4, 0.005));
  const ros::Time start = ros::Time::now();
  ros::Time seen = start;
  ros::WallTime moved = ros::WallTime::now();
  while (!buffer.canTransform(target, source, stamp)) {
    const ros::Time now = ros::Time::now();
    if (now - start >= timeout || now < start) break;
    if (ros::isInitialized() && !ros::ok()) break;
    const ros::WallTime wall = ros::WallTime::now();
    if (now != seen) {
      seen = now;
      moved = wall;
    } else if (wall - moved >= stall) {
      break;
    }
    poll.sleep();
  }
  return buffer.lookupTransform(target, source, stamp);  // throws the reason if it is not there
}

}  // namespace sar::common
