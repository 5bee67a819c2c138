// recorder: records the topics whose names match a regular expression into a bag, as
// `rosbag record -e REGEX -O BAG [--lz4|--bz2]` does, in one thread. rosbag record hands each
// message from its subscription threads to a writer thread through a queue: three threads woken
// per message, ~1 700 messages a wall second in a mission at twice real time. Here the spinner
// that receives a message writes it into the bag's chunk buffer (the bag writes a chunk to disk
// when it is full), so a message costs the one wake-up roscpp's receive path makes anyway.
//
//   recorder -O BAG -e REGEX [--lz4|--bz2] [__name:=NAME]
//
// Each message is stamped with the ROS time at which it was received (sim time under
// /use_sim_time, from the first /clock on), with its publisher's connection header (latched topics
// replay latched). The master is asked for new topics every second. The bag is written as
// BAG.active and renamed to BAG when it is closed, on SIGINT or SIGTERM.
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <topic_tools/shape_shifter.h>

#include <csignal>
#include <cstdio>
#include <map>
#include <regex>
#include <string>
#include <vector>

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

int usage(const char* why) {
  std::fprintf(stderr, "recorder: %s\nusage: recorder -O BAG -e REGEX [--lz4|--bz2]\n", why);
  return 2;
}

class Recorder {
 public:
  Recorder(const std::string& path, const std::regex& topics,
           rosbag::compression::CompressionType compression)
      : path_(path), active_(path + ".active"), topics_(topics) {
    bag_.setCompression(compression);
    bag_.open(active_, rosbag::bagmode::Write);
  }

  // Subscribes to every advertised topic that matches and is not recorded yet.
  void discover(ros::NodeHandle& nh) {
    ros::master::V_TopicInfo infos;
    if (!ros::master::getTopics(infos)) return;
    for (const auto& info : infos) {
      if (subs_.count(info.name) || !std::regex_match(info.name, topics_)) continue;
      boost::function<void(const ros::MessageEvent<const topic_tools::ShapeShifter>&)> cb =
          [this, topic = info.name](const ros::MessageEvent<const topic_tools::ShapeShifter>& e) {
            write(topic, e);
          };
      subs_[info.name] = nh.subscribe<topic_tools::ShapeShifter>(info.name, 100, cb);
      ROS_INFO("recorder: subscribed to %s", info.name.c_str());
    }
  }

  // Closes the bag and gives it its final name; the number of messages written.
  uint64_t close() {
    subs_.clear();
    bag_.close();
    if (std::rename(active_.c_str(), path_.c_str()) != 0) {
      ROS_ERROR("recorder: could not rename %s to %s", active_.c_str(), path_.c_str());
    }
    return written_;
  }

 private:
  void write(const std::string& topic,
             const ros::MessageEvent<const topic_tools::ShapeShifter>& e) {
    try {
      bag_.write(topic, ros::Time::now(), *e.getConstMessage(), e.getConnectionHeaderPtr());
      ++written_;
    } catch (const rosbag::BagException& ex) {
      ROS_ERROR_THROTTLE(5.0, "recorder: %s: %s", topic.c_str(), ex.what());
    }
  }

  std::string path_, active_;
  std::regex topics_;
  rosbag::Bag bag_;
  std::map<std::string, ros::Subscriber> subs_;
  uint64_t written_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "recorder", ros::init_options::NoSigintHandler);
  std::string path, regex;
  auto compression = rosbag::compression::Uncompressed;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-O" && i + 1 < argc) {
      path = argv[++i];
    } else if (a == "-e" && i + 1 < argc) {
      regex = argv[++i];
    } else if (a == "--lz4") {
      compression = rosbag::compression::LZ4;
    } else if (a == "--bz2") {
      compression = rosbag::compression::BZ2;
    } else {
      return usage(("unknown argument " + a).c_str());
    }
  }
  if (path.empty() || regex.empty()) return usage("-O BAG and -e REGEX are required");
  std::regex topics;
  try {
    topics = std::regex(regex, std::regex::ECMAScript | std::regex::optimize);
  } catch (const std::regex_error& e) {
    return usage(("bad regular expression: " + std::string(e.what())).c_str());
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  ros::NodeHandle nh;
  Recorder recorder(path, topics, compression);
  ROS_INFO("recorder: recording %s into %s", regex.c_str(), path.c_str());
  // nothing is recorded before the time is valid (under sim time: the first /clock), as rosbag
  // record does: a bag holds no time 0
  while (!g_stop && ros::ok() && !ros::Time::waitForValid(ros::WallDuration(0.1))) {
  }
  ros::WallTime next_discovery;
  while (!g_stop && ros::ok()) {
    if (ros::WallTime::now() >= next_discovery) {
      recorder.discover(nh);
      next_discovery = ros::WallTime::now() + ros::WallDuration(1.0);
    }
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.1));
  }
  const uint64_t n = recorder.close();
  ROS_INFO("recorder: %lu messages in %s", static_cast<unsigned long>(n), path.c_str());
  ros::shutdown();
  return 0;
}
