<?xml version="1.0"?>
<package format="2">
  <name>sar</name>
  <version>0.1.0</version>
  <description>sar: a Rover and a UAV search an arena for distressed persons, track them and
    deliver supplies; a Base Station runs the mission. C++ cores and nodes, rospy nodes, the
    Bullet simulator and the launcher.</description>
  <maintainer email="sar@example.org">sar developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rospy</depend>
  <depend>sar_msgs</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>actionlib</depend>
  <depend>yaml-cpp</depend>
  <test_depend>rostest</test_depend>
</package>
