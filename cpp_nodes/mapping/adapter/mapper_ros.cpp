#include "adapter/mapper_ros.h"

#include <nav_msgs/MapMetaData.h>
#include <nav_msgs/OccupancyGrid.h>
#include <tf2/exceptions.h>

#include "adapter/ros_conversions.h"
#include "sar_common/tf_wait.h"
#include "sar_mapping/map_io.h"

namespace sar::mapping_ros {

MapperRos::MapperRos(ros::NodeHandle& nh, ros::NodeHandle& pnh, MapperParams params)
    : p_(std::move(params)), mapper_(p_.mapper), tf_listener_(tf_) {
  map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>(p_.map_topic, 1, true);
  meta_pub_ = nh.advertise<nav_msgs::MapMetaData>(p_.map_topic + "_metadata", 1, true);
  updates_pub_ = nh.advertise<map_msgs::OccupancyGridUpdate>(p_.map_topic + "_updates", 10);
  scan_sub_ = nh.subscribe(p_.scan_topic, 20, &MapperRos::onScan, this);
  save_srv_ = pnh.advertiseService("save_map", &MapperRos::onSave, this);
  map_timer_ = nh.createTimer(ros::Duration(1.0 / p_.publish_rate_hz),
                              [this](const ros::TimerEvent&) { publishMap(); });
  if (p_.updates_rate_hz > 0)
    updates_timer_ = nh.createTimer(ros::Duration(1.0 / p_.updates_rate_hz),
                                    [this](const ros::TimerEvent&) { publishUpdates(); });
}

void MapperRos::onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  geometry_msgs::TransformStamped t;
  try {
    t = common::lookupTransformWaiting(tf_, p_.map_frame, msg->header.frame_id, msg->header.stamp,
                                       ros::Duration(p_.tf_timeout_s));
  } catch (const tf2::TransformException& e) {
    ++dropped_no_tf_;
    ROS_WARN_THROTTLE(5.0, "mapper: scan dropped (%ld so far), no pose: %s", dropped_no_tf_,
                      e.what());
    return;
  }
  mapper_.insertScan(fromLaserScan(*msg), toEigen(t.transform));
  const auto c = mapper_.takeChanges();
  pending_.add(c.cells);
  geometry_changed_ = geometry_changed_ || c.geometry_changed;
  last_stamp_ = msg->header.stamp;
  ++scans_;
}

void MapperRos::publishMap() {
  const auto& g = mapper_.grid();
  if (g.emptyGrid()) return;
  nav_msgs::OccupancyGrid msg;
  msg.header.frame_id = p_.map_frame;
  msg.header.stamp = last_stamp_;
  toOccupancyGrid(g, &msg);
  msg.info.map_load_time = last_stamp_;
  map_pub_.publish(msg);
  meta_pub_.publish(msg.info);
  pending_ = mapping::CellBox();
  geometry_changed_ = false;
}

void MapperRos::publishUpdates() {
  if (geometry_changed_) {
    publishMap();  // an update cannot change the geometry: clients need the whole grid
    return;
  }
  if (pending_.empty()) return;
  map_msgs::OccupancyGridUpdate u;
  u.header.frame_id = p_.map_frame;
  u.header.stamp = last_stamp_;
  if (toUpdate(mapper_.grid(), pending_, &u)) updates_pub_.publish(u);
  pending_ = mapping::CellBox();
}

bool MapperRos::onSave(map_msgs::SaveMap::Request& req, map_msgs::SaveMap::Response&) {
  const std::string prefix = req.filename.data;
  if (prefix.empty()) {
    ROS_ERROR("mapper: save_map: empty filename (a path prefix, e.g. /tmp/run1/map)");
    return false;
  }
  try {
    const std::string yaml = mapping::saveMapServer(mapper_.grid(), prefix);
    if (!mapper_.writeOctomap(prefix + ".bt")) {
      ROS_ERROR("mapper: save_map: cannot write %s.bt", prefix.c_str());
      return false;
    }
    ROS_INFO("mapper: saved %s (+ .pgm, .bt) after %ld scans", yaml.c_str(), scans_);
    publishMap();  // the map topic then holds exactly the saved grid
  } catch (const std::exception& e) {
    ROS_ERROR("mapper: save_map: %s", e.what());
    return false;
  }
  return true;
}

}  // namespace sar::mapping_ros
