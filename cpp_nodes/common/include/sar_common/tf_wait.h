// A TF lookup that waits for the transform at a stamp without stalling with a stopped clock.
//
// tf2_ros::Buffer::lookupTransform(target, source, stamp, timeout) polls until ROS time has moved
// on by the timeout. While the clock stands still (a simulator that stopped, a paused bag) that
// never happens, and a node with one callback thread then answers none of its services, timers or
// other subscribers. lookupTransformWaiting waits the same way while the clock runs and gives up
// once ROS time has not moved for `stall` of wall time.
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <ros/duration.h>
#include <ros/time.h>
#include <tf2/buffer_core.h>

#include <string>

namespace sar::common {

// Wall time without a tick of the clock after which a waiting lookup is given up.
inline const ros::WallDuration kClockStall(0.5);

// The transform target <- source at `stamp` (ros::Time(0): the latest), waiting up to `timeout`
// of ROS time for it. Throws tf2::TransformException, as tf2_ros does, when it does not come: the
// timeout passed, the clock stood still for `stall`, time jumped back, or ROS shut down.
geometry_msgs::TransformStamped lookupTransformWaiting(
    const tf2::BufferCore& buffer, const std::string& target, const std::string& source,
    const ros::Time& stamp, const ros::Duration& timeout,
    const ros::WallDuration& stall = kClockStall);

}  // namespace sar::common
