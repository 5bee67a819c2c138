// The costmap's ROS side: the map (OccupancyGrid) and the latest LaserScan in, TF for the
// window's centre and the scan's pose, the combined costs out on ~costmap as an OccupancyGrid
// (costmap_2d's cost -> occupancy table, sar/costmap.h). Service ~clear (std_srvs/Empty): forgets
// the latest scan's marks and publishes the costmap from the map alone; the next scan marks again
// (the costmap keeps no other memory: its obstacles are the map's and the latest scan's).
#pragma once

#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <optional>

#include "adapter/mapping_params.h"
#include "sar_mapping/costmap.h"

namespace sar::mapping_ros {

class CostmapRos {
 public:
  CostmapRos(ros::NodeHandle& nh, ros::NodeHandle& pnh, CostmapParams params);

 private:
  void update();
  bool placeWindow();
  void markScan();
  bool clear(std_srvs::Empty::Request& req, std_srvs::Empty::Response& res);

  CostmapParams p_;
  costmap::Costmap costmap_;
  std::optional<mapping::Grid2D> map_, keepout_;
  sensor_msgs::LaserScan::ConstPtr scan_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener tf_listener_;
  ros::Subscriber map_sub_, scan_sub_;
  ros::Publisher pub_;
  ros::ServiceServer clear_srv_;
  ros::Timer timer_;
};

}  // namespace sar::mapping_ros
