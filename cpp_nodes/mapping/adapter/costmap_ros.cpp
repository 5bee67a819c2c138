#include "adapter/costmap_ros.h"

#include <tf2/exceptions.h>

#include <cmath>

#include "adapter/ros_conversions.h"
#include "sar_common/tf_wait.h"
#include "sar_mapping/map_io.h"

namespace sar::mapping_ros {

CostmapRos::CostmapRos(ros::NodeHandle& nh, ros::NodeHandle& pnh, CostmapParams params)
    : p_(std::move(params)), costmap_(p_.costmap), tf_listener_(tf_) {
  if (!p_.keepout_map.empty())
    keepout_ = mapping::loadMapServer(p_.keepout_map);  // throws MapIoError
  pub_ = pnh.advertise<nav_msgs::OccupancyGrid>("costmap", 1, true);
  map_sub_ = nh.subscribe<nav_msgs::OccupancyGrid>(
      p_.map_topic, 1,
      [this](const nav_msgs::OccupancyGrid::ConstPtr& m) { map_ = fromOccupancyGrid(*m); });
  if (p_.mark_scan)
    scan_sub_ = nh.subscribe<sensor_msgs::LaserScan>(
        p_.scan_topic, 1, [this](const sensor_msgs::LaserScan::ConstPtr& s) { scan_ = s; });
  timer_ = nh.createTimer(ros::Duration(1.0 / p_.publish_rate_hz),
                          [this](const ros::TimerEvent&) { update(); });
  clear_srv_ = pnh.advertiseService("clear", &CostmapRos::clear, this);
}

bool CostmapRos::clear(std_srvs::Empty::Request& /*req*/, std_srvs::Empty::Response& /*res*/) {
  // ros::spin is single-threaded: no update runs meanwhile.
  scan_.reset();
  ROS_INFO("costmap: cleared (the latest scan's marks forgotten until the next scan)");
  update();
  return true;
}

bool CostmapRos::placeWindow() {
  const double res = p_.resolution_m;
  if (!p_.local) {
    // The global costmap spans the map (or the keep-out map before a map arrives), on the map's
    // corner, with cells of its own resolution.
    const mapping::Grid2D* g = map_ ? &*map_ : nullptr;
    if (g == nullptr || g->emptyGrid()) return false;
    const int w = static_cast<int>(std::ceil(g->width() * g->resolution() / res - 1e-9));
    const int h = static_cast<int>(std::ceil(g->height() * g->resolution() / res - 1e-9));
    costmap_.resize(res, g->originX(), g->originY(), w, h);
    return true;
  }
  geometry_msgs::TransformStamped t;
  try {
    t = common::lookupTransformWaiting(tf_, p_.map_frame, p_.base_frame, ros::Time(0),
                                       ros::Duration(p_.tf_timeout_s));
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "costmap: no robot pose: %s", e.what());
    return false;
  }
  // A rolling window on the lattice of its resolution, centred on the robot.
  const int n = static_cast<int>(std::lround(p_.window_size_m / res));
  const double ox = std::floor(t.transform.translation.x / res - n / 2.0) * res;
  const double oy = std::floor(t.transform.translation.y / res - n / 2.0) * res;
  costmap_.resize(res, ox, oy, n, n);
  return true;
}

void CostmapRos::markScan() {
  if (!scan_) return;
  geometry_msgs::TransformStamped t;
  try {
    t = common::lookupTransformWaiting(tf_, p_.map_frame, scan_->header.frame_id,
                                       scan_->header.stamp, ros::Duration(p_.tf_timeout_s));
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "costmap: scan not used, no pose: %s", e.what());
    return;
  }
  const Eigen::Isometry3d pose = toEigen(t.transform);
  const Eigen::Vector3d o = pose.translation();
  const mapping::Scan s = fromLaserScan(*scan_);
  for (size_t i = 0; i < s.ranges.size(); ++i) {
    const auto kind = mapping::classifyBeam(s.ranges[i], s.range_min, s.range_max, p_.max_range_m);
    if (kind == mapping::BeamKind::kDropped) continue;
    const double len =
        kind == mapping::BeamKind::kHit ? static_cast<double>(s.ranges[i]) : p_.scan_clear_range_m;
    if (len <= 0) continue;
    const double a = s.angle_min + static_cast<double>(i) * s.angle_increment;
    const Eigen::Vector3d e = pose * Eigen::Vector3d(std::cos(a) * len, std::sin(a) * len, 0.0);
    costmap_.clearRay(o.x(), o.y(), e.x(), e.y());
    if (kind == mapping::BeamKind::kHit) costmap_.markHit(e.x(), e.y());
  }
}

void CostmapRos::update() {
  if (!placeWindow()) return;
  if (map_) costmap_.setObstacles(*map_);
  if (p_.mark_scan) markScan();
  if (keepout_) costmap_.setKeepout(*keepout_);
  costmap_.update();
  nav_msgs::OccupancyGrid msg;
  msg.header.frame_id = p_.map_frame;
  msg.header.stamp = ros::Time::now();
  msg.info.resolution = static_cast<float>(costmap_.resolution());
  msg.info.width = static_cast<uint32_t>(costmap_.width());
  msg.info.height = static_cast<uint32_t>(costmap_.height());
  msg.info.origin.position.x = costmap_.originX();
  msg.info.origin.position.y = costmap_.originY();
  msg.info.origin.orientation.w = 1.0;
  msg.info.map_load_time = msg.header.stamp;
  msg.data = costmap_.toOccupancyGrid();
  pub_.publish(msg);
}

}  // namespace sar::mapping_ros
