// slam_offline: the SLAM on a recorded bag, as fast as it goes (`./sar map`, docs/slam.md).
//   slam_offline BAG [--scan TOPIC] [--odom TOPIC] [--out DIR] [--param NAME=VALUE]...
// Frames come from the bag: the scan's frame_id, the odometry's child frame, /tf_static (a
// scan frame without a transform is taken as mounted at the base). Writes map.png, map.yaml,
// trajectory.txt and graph.png into DIR; progress on stderr, a JSON summary on stdout.
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "adapter/slam_params.h"
#include "sar_common/param_schema.h"
#include "sar_common/planar_msgs.h"
#include "sar_slam/export.h"
#include "sar_slam/slam.h"
#include "tools/bag_input.h"

namespace {

using sar::slam::Pose2;
using sar::slam_offline::cleanFrame;

struct Args {
  std::string bag, scan_topic, odom_topic, out = ".";
  std::map<std::string, std::string> params;
  std::string schema = SAR_SLAM_SCHEMA;
};

int usage(const char* why) {
  std::fprintf(stderr,
               "usage: slam_offline BAG [--scan TOPIC] [--odom TOPIC] [--out DIR] "
               "[--param NAME=VALUE]...\n%s%s",
               why, *why ? "\n" : "");
  return 2;
}

Eigen::Isometry3d toIsometry(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  if (q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();
  out.linear() = q.normalized().toRotationMatrix();
  return out;
}

// A YAML scalar as the schema would read it from a file.
sar::common::ParamValue parseValue(const std::string& text) {
  if (text == "true" || text == "True") return sar::common::ParamValue(true);
  if (text == "false" || text == "False") return sar::common::ParamValue(false);
  char* end = nullptr;
  const long long i = std::strtoll(text.c_str(), &end, 10);
  if (end && *end == '\0' && !text.empty()) return sar::common::ParamValue(static_cast<int64_t>(i));
  const double d = std::strtod(text.c_str(), &end);
  if (end && *end == '\0' && !text.empty()) return sar::common::ParamValue(d);
  return sar::common::ParamValue(text);
}

// The topic of `type` given, else the only one, else the one whose name contains `hint`.
std::string pickTopic(const std::map<std::string, std::string>& topics, const std::string& type,
                      const std::string& hint) {
  std::vector<std::string> found;
  for (const auto& [topic, t] : topics)
    if (t == type) found.push_back(topic);
  if (found.empty()) return "";
  for (const auto& f : found)
    if (f.find(hint) != std::string::npos) return f;
  return found.front();
}

// On a terminal one line redrawn in place; into a file or pipe one line per report.
void progress(size_t done, size_t total, double wall_s, bool final, bool tty) {
  const int width = 40;
  const double frac = total ? static_cast<double>(done) / total : 1.0;
  const int filled = static_cast<int>(frac * width);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "%s[%s] %3.0f%% %zu/%zu scans %6.0f scans/s", tty ? "\r" : "", bar.c_str(),
               100.0 * frac, done, total, wall_s > 0 ? done / wall_s : 0.0);
  if (final || !tty) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (s == "--scan") {
      a.scan_topic = next();
    } else if (s == "--odom") {
      a.odom_topic = next();
    } else if (s == "--out") {
      a.out = next();
    } else if (s == "--schema") {
      a.schema = next();
    } else if (s == "--param") {
      const std::string kv = next();
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) return usage("--param needs NAME=VALUE");
      a.params[kv.substr(0, eq)] = kv.substr(eq + 1);
    } else if (s == "-h" || s == "--help") {
      usage("");
      return 0;
    } else if (!s.empty() && s[0] == '-') {
      return usage(("unknown option " + s).c_str());
    } else if (a.bag.empty()) {
      a.bag = s;
    } else {
      return usage("one bag only");
    }
  }
  if (a.bag.empty()) return usage("no bag given");

  sar::slam_ros::SlamNodeParams params;
  try {
    std::map<std::string, sar::common::ParamValue> values;
    for (const auto& [k, v] : a.params) values.emplace(k, parseValue(v));
    const auto schema = sar::common::ParamSchema::fromYamlFile(a.schema);
    params = sar::slam_ros::fromValues(schema.resolve(values, "slam_offline: bad parameters: "));
  } catch (const sar::common::ParamError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);

  rosbag::Bag bag;
  try {
    bag.open(a.bag, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    std::fprintf(stderr, "slam_offline: cannot read %s: %s\n", a.bag.c_str(), e.what());
    return 1;
  }
  std::map<std::string, std::string> topics;  // topic -> type
  {
    rosbag::View all(bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) topics[c->topic] = c->datatype;
  }
  if (a.scan_topic.empty()) a.scan_topic = pickTopic(topics, "sensor_msgs/LaserScan", "scan");
  if (a.odom_topic.empty()) a.odom_topic = pickTopic(topics, "nav_msgs/Odometry", "odom");
  if (a.scan_topic.empty() || !topics.count(a.scan_topic)) {
    std::fprintf(stderr, "slam_offline: %s has no sensor_msgs/LaserScan topic%s%s\n", a.bag.c_str(),
                 a.scan_topic.empty() ? "" : " ", a.scan_topic.c_str());
    return 1;
  }
  // Static transforms and odometry first (small), then the scans in one pass.
  sar::slam_offline::StaticTree tree;
  {
    rosbag::View v(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf_static", "tf_static"}));
    for (const rosbag::MessageInstance& m : v) {
      const auto msg = m.instantiate<tf2_msgs::TFMessage>();
      if (!msg) continue;
      for (const auto& t : msg->transforms)
        tree.add(t.header.frame_id, t.child_frame_id, toIsometry(t.transform));
    }
  }
  std::vector<sar::slam_offline::OdomSample> odom;
  std::string base_frame, odom_frame;
  if (!a.odom_topic.empty() && topics.count(a.odom_topic)) {
    rosbag::View v(bag, rosbag::TopicQuery(a.odom_topic));
    for (const rosbag::MessageInstance& m : v) {
      const auto msg = m.instantiate<nav_msgs::Odometry>();
      if (!msg) continue;
      const double t = msg->header.stamp.isZero() ? m.getTime().toSec() : msg->header.stamp.toSec();
      odom.push_back({t, Pose2(msg->pose.pose.position.x, msg->pose.pose.position.y,
                               sar::common::yawOf(msg->pose.pose.orientation))});
      base_frame = cleanFrame(msg->child_frame_id);
      odom_frame = cleanFrame(msg->header.frame_id);
    }
    std::sort(odom.begin(), odom.end(),
              [](const auto& l, const auto& r) { return l.stamp < r.stamp; });
  }
  if (odom.empty()) {
    std::fprintf(stderr,
                 "slam_offline: no odometry (%s); scans are predicted to stay where the last one "
                 "was\n",
                 a.odom_topic.empty() ? "no nav_msgs/Odometry topic" : a.odom_topic.c_str());
  }
  std::fprintf(stderr, "slam_offline: scans %s, odometry %s (%s -> %s)\n", a.scan_topic.c_str(),
               odom.empty() ? "none" : a.odom_topic.c_str(), odom_frame.c_str(),
               base_frame.c_str());

  sar::slam::Slam slam(params.slam);
  rosbag::View scans(bag, rosbag::TopicQuery(a.scan_topic));
  const size_t total = scans.size();
  std::map<std::string, Eigen::Isometry3d> mounts;
  std::set<std::string> warned;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  size_t done = 0;
  double first_stamp = NAN, last_stamp = NAN;
  const bool tty = isatty(2);
  for (const rosbag::MessageInstance& m : scans) {
    const auto msg = m.instantiate<sensor_msgs::LaserScan>();
    if (!msg) continue;
    const double stamp =
        msg->header.stamp.isZero() ? m.getTime().toSec() : msg->header.stamp.toSec();
    if (std::isnan(first_stamp)) first_stamp = stamp;
    last_stamp = stamp;
    const std::string frame = cleanFrame(msg->header.frame_id);
    auto mount = mounts.find(frame);
    if (mount == mounts.end()) {
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      const bool known =
          !base_frame.empty() && (frame == base_frame || tree.lookup(base_frame, frame, &t));
      if (!known && warned.insert(frame).second) {
        std::fprintf(stderr,
                     "slam_offline: no transform %s -> %s in /tf_static; the scanner is taken as "
                     "mounted at the base\n",
                     base_frame.empty() ? "(base)" : base_frame.c_str(), frame.c_str());
      }
      mount = mounts.emplace(frame, t).first;
    }
    sar::slam::RangeScan rs;
    rs.angle_min = msg->angle_min;
    rs.angle_increment = msg->angle_increment;
    rs.range_min = msg->range_min;
    rs.range_max = msg->range_max;
    rs.ranges = msg->ranges;
    slam.addScan(stamp, sar::slam_offline::interpolate(odom, stamp),
                 sar::slam::toBasePoints(rs, mount->second, params.map_max_range_m));
    ++done;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_print).count() > (tty ? 0.1 : 2.0)) {
      progress(done, total, std::chrono::duration<double>(now - t0).count(), false, tty);
      last_print = now;
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress(done, total, wall_s, true, tty);
  bag.close();
  if (done == 0) {
    std::fprintf(stderr, "slam_offline: no scans on %s\n", a.scan_topic.c_str());
    return 1;
  }
  std::string error;
  const auto w0 = std::chrono::steady_clock::now();
  if (!sar::slam::writeOutputs(slam, a.out, &error)) {
    std::fprintf(stderr, "slam_offline: %s\n", error.c_str());
    return 1;
  }
  const double write_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const auto& st = slam.stats();
  const double span = last_stamp - first_stamp;
  std::printf(
      "{\"scans\": %zu, \"keyframes\": %zu, \"matched\": %d, \"refused\": %d, "
      "\"loop_attempts\": %d, \"loop_closures\": %d, \"loop_rejected\": %d, \"wall_s\": %.3f, "
      "\"scans_per_s\": %.1f, \"bag_span_s\": %.3f, \"realtime_factor\": %.2f, \"write_s\": %.3f, "
      "\"out\": \"%s\"}\n",
      done, slam.keyframes().size(), st.matched, st.refused, st.loop_attempts, st.loop_closures,
      st.loop_rejected, wall_s, done / std::max(wall_s, 1e-9), span, span / std::max(wall_s, 1e-9),
      write_s, a.out.c_str());
  std::fprintf(
      stderr,
      "slam_offline: %zu scans in %.1f s (%.0f scans/s, %.1fx real time), "
      "%zu keyframes, %d loop closures; wrote %s/{map.png,map.yaml,trajectory.txt,graph.png}\n",
      done, wall_s, done / std::max(wall_s, 1e-9), span / std::max(wall_s, 1e-9),
      slam.keyframes().size(), st.loop_closures, a.out.c_str());
  return 0;
}
