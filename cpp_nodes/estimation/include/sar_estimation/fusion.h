// Sensor fusion around the planar EKF (robot_localization's dual-EKF pattern, TR 5.2.2). No ROS.
//
// - BufferedFilter: one EKF that honours time stamps. Measurements are applied in stamp order;
//   one that arrives late (motion capture is ~4 ms old when it arrives, after IMU samples taken
//   later) is inserted into a short history: the filter is rolled back to the state just before
//   its stamp and the later measurements are replayed (robot_localization's smooth_lagged_data).
//   Measurements older than the history are rejected and counted. Pose measurements pass a
//   Mahalanobis gate; if every pose is gated for longer than gate_reset_s the filter is taken to
//   be lost and is reset to the measured pose.
// - StampOrder: measurements of several streams come in arrival order, and a stream that falls
//   behind (a connection whose socket is read late in a loaded process) delivers a burst of old
//   measurements after the others' newer ones; each would roll the filters back and replay
//   everything after it. StampOrder holds each measurement until every live stream has passed
//   its stamp (delivered a later one, or its next is not due before it) and releases them in
//   stamp order; only a measurement later than the window still goes through the replay.
// - Estimator: the odom-frame filter (wheel twist + gyro: continuous, never jumps) and, when
//   motion capture is the localisation source, the map-frame filter (the same + mocap pose), and
//   the transform map <- odom = map_T_base (odom_T_base)^-1 of the two at one stamp.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sar_common/param_schema.h"
#include "sar_estimation/ekf.h"

namespace sar::estimation {

constexpr double kClockJumpS =
    5.0;  // a measurement this much older than the filter: the clock went back

struct Measurement {
  enum class Kind { kTwist, kGyro, kPose };
  double stamp = 0.0;  // [s] the sensor's time stamp
  Kind kind = Kind::kGyro;
  Eigen::Vector3d z =
      Eigen::Vector3d::Zero();  // twist (v, w, -), gyro (w_z, -, -), pose (x, y, yaw)
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();  // its covariance (twist: diagonal)

  static Measurement twist(double stamp, double v, double w, double var_v, double var_w);
  static Measurement gyro(double stamp, double wz, double var);
  static Measurement pose(double stamp, const Pose2& p, const Eigen::Matrix3d& cov);
};

const char* kindName(Measurement::Kind kind);  // twist, gyro, pose

enum class Outcome { kApplied, kGated, kTooOld, kInitialised, kReset, kUnused };
const char* outcomeName(Outcome outcome);  // applied, gated, too_old, initialised, reset, unused

// An EKF with a history of measurements and states for delayed measurements.
class BufferedFilter {
 public:
  BufferedFilter(const PlanarEkf& ekf, double history_s, double pose_gate_chi2 = 0.0,
                 double gate_reset_s = 0.0, bool pose_initialised = true);

  Outcome add(const Measurement& m);

  double t() const { return ekf_.t(); }
  const PlanarEkf& ekf() const { return ekf_; }
  bool poseInitialised() const { return pose_initialised_; }
  std::optional<double> lastPoseStamp() const { return last_pose_stamp_; }
  // too_old, delayed, replayed, <kind>_<outcome> (gyro_applied, pose_gated, ...), pose_initialised
  const std::map<std::string, int64_t>& counts() const { return counts_; }
  int64_t count(const std::string& name) const;

 private:
  struct Entry {
    Measurement m;
    PlanarEkf after;  // the state after m
    bool pose_initialised;
  };
  Outcome apply(const Measurement& m, bool replay);
  void record(const Measurement& m) { hist_.push_back({m, ekf_, pose_initialised_}); }
  void prune();

  PlanarEkf ekf_;
  double history_s_, pose_gate_chi2_, gate_reset_s_;
  bool pose_initialised_;
  std::map<std::string, int64_t> counts_;
  std::optional<double> last_pose_stamp_;  // of the last accepted pose
  std::optional<double> gated_since_;
  std::deque<Entry> hist_;
  PlanarEkf base_;  // the state before the first entry of the history
  bool base_pose_initialised_;
};

// A reorder buffer for items of several streams (see the file's comment).
//
// An item is released once every live stream has passed its stamp: the stream has delivered a
// later one, or its next is not due before it (newest stamp + 3/4 of the stream's period, learnt
// from its stamps: periodic sensors are not waited for a period; a stream whose period is not
// known yet is waited for). A stream is live if it has delivered within window_s of the newest
// stamp of all, so one that stalls or stops (motion capture out of sight) holds the others back
// by at most window_s. A stamp more than jump_s older than the newest is a clock that went back:
// everything held is released and the buffer starts over.
template <typename Item>
class StampOrder {
 public:
  static constexpr double kDueFraction = 0.75;  // of a stream's period: its next comes no earlier

  explicit StampOrder(double window_s, double jump_s = kClockJumpS)
      : window_s_(window_s), jump_s_(jump_s) {}

  void push(const std::string& stream, double stamp, Item item) {
    if (stamp < newest() - jump_s_) {
      for (auto& i : releaseAll()) ready_.push_back(std::move(i));
      latest_.clear();
      period_.clear();
    }
    auto last = latest_.find(stream);
    if (last == latest_.end() || stamp > last->second) {
      if (last != latest_.end()) {
        const double gap = stamp - last->second;
        // the mean of gaps up to 1.5 periods: a sample lost now and then, or a dropout, is no
        // period
        if (gap < window_s_) {
          auto period = period_.find(stream);
          if (period == period_.end()) {
            period_[stream] = gap;
          } else if (gap <= 1.5 * period->second) {
            period->second = 0.9 * period->second + 0.1 * gap;
          }
        }
      }
      latest_[stream] = stamp;
    }
    heap_.push_back({stamp, seq_++, std::move(item)});
    std::push_heap(heap_.begin(), heap_.end(), std::greater<Held>());
  }

  // The released items, in stamp order.
  std::vector<Item> popReady() {
    std::vector<Item> out = std::move(ready_);
    ready_.clear();
    if (heap_.empty()) return out;
    const double newest_stamp = newest();
    double horizon = std::numeric_limits<double>::infinity();
    for (const auto& [stream, t] : latest_) {
      if (t < newest_stamp - window_s_) continue;
      auto period = period_.find(stream);
      horizon =
          std::min(horizon, t + kDueFraction * (period == period_.end() ? 0.0 : period->second));
    }
    while (!heap_.empty() && heap_.front().stamp <= horizon) out.push_back(pop());
    return out;
  }

  // Everything held, in stamp order (the end of a recording).
  std::vector<Item> releaseAll() {
    std::vector<Item> out = std::move(ready_);
    ready_.clear();
    while (!heap_.empty()) out.push_back(pop());
    return out;
  }

  size_t size() const { return heap_.size() + ready_.size(); }

 private:
  struct Held {
    double stamp;
    uint64_t seq;  // ties in stamp keep arrival order
    Item item;
    bool operator>(const Held& o) const { return stamp != o.stamp ? stamp > o.stamp : seq > o.seq; }
  };
  double newest() const {
    double n = -std::numeric_limits<double>::infinity();
    for (const auto& kv : latest_) n = std::max(n, kv.second);
    return n;
  }
  Item pop() {  // the earliest: to the back, then moved out
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<Held>());
    Item item = std::move(heap_.back().item);
    heap_.pop_back();
    return item;
  }

  double window_s_, jump_s_;
  std::vector<Held> heap_;  // a min-heap by (stamp, seq)
  uint64_t seq_ = 0;
  std::map<std::string, double> latest_, period_;
  std::vector<Item> ready_;
};

enum class LocalizationSource { kMocap, kSlam, kNone };

// The estimator's settings; the defaults and their reasons are declared once, in the node's
// schema (cpp_nodes/estimation/config/state_estimator.yaml): build it with configFromParams.
struct EstimatorConfig {
  LocalizationSource source = LocalizationSource::kMocap;
  ProcessNoise noise;
  double history_s = 0.5;
  double mocap_gate_chi2 = 0.0;
  double gate_reset_s = 0.0;
  double publish_rate_hz = 50.0;
  double init_speed_var = 1.0;
  double init_bias_var = 1e-4;
  double odom_yaw_rate_min_std = 0.0;
  double gyro_min_std = 0.0;
  double mocap_min_position_std = 0.0;
  double mocap_min_yaw_std = 0.0;
  double init_pose_var = 1e-9;  // the odom frame's origin is the start pose, exactly
};

// From the node's resolved parameters (the schema's names); ParamError for an unknown source.
EstimatorConfig configFromParams(const common::ParamValues& p);

// What the node publishes, all at one stamp.
struct Output {
  double stamp = 0.0;
  Pose2 odom_pose;          // odom_T_base
  double v = 0.0, w = 0.0;  // in base_link, from the odom filter
  Cov odom_cov = Cov::Zero();
  std::optional<Pose2> map_pose;  // map_T_base (mocap source only)
  Cov map_cov = Cov::Zero();
  std::optional<Pose2> map_odom;  // map_T_odom to publish; none: not ours (slam)
};

// Both filters and the choice of who owns map -> odom (`source`): mocap: the map filter's
// map_T_odom; slam: none (SLAM publishes it); none: identity (odom anchored to the map at start),
// so that the TF tree is complete without any localisation.
class Estimator {
 public:
  explicit Estimator(const EstimatorConfig& cfg) : cfg_(cfg) {}

  // A raw measurement (the sensor's own variances): the schema's variance floors are applied.
  // The outcome of the filter it is for: a pose the map filter's (unused without one), the
  // others the odom filter's.
  Outcome add(const Measurement& raw);
  Outcome addTwist(double stamp, double v, double w, double var_v, double var_w) {
    return add(Measurement::twist(stamp, v, w, var_v, var_w));
  }
  Outcome addGyro(double stamp, double wz, double var) {
    return add(Measurement::gyro(stamp, wz, var));
  }
  Outcome addMocap(double stamp, const Pose2& p, const Eigen::Matrix3d& cov) {
    return add(Measurement::pose(stamp, p, cov));
  }

  // True when an output is due at the publish rate (driven by measurement stamps).
  bool outputDue() const;
  // The newest state of both filters at one stamp; none before the first measurement.
  std::optional<Output> output();

  double gyroBias() const;
  int restarts() const { return restarts_; }  // how often the clock went back
  const BufferedFilter* odom() const { return odom_ ? &*odom_ : nullptr; }
  const BufferedFilter* map() const { return map_ ? &*map_ : nullptr; }
  // "odom {applied: n, ...}; map {...}; mocap_age_s 0.01", for the node's log
  std::string stats() const;

 private:
  void start(double t);

  EstimatorConfig cfg_;
  std::optional<BufferedFilter> odom_, map_;
  double last_output_ = -std::numeric_limits<double>::infinity();
  int restarts_ = 0;
};

}  // namespace sar::estimation
