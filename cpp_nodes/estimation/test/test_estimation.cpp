// The state estimator's core on a seeded synthetic skid-steer run (wheel twist with scale errors,
// a biased gyro, motion capture with noise and latency): tracking and consistency, map -> odom,
// dead reckoning, the gate and its reset, dropouts, delayed measurements and their history, the
// localisation sources, clock restarts, the stamp-order buffer, and the EKF against the textbook
// matrix form.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "sar_common/param_schema.h"
#include "sar_estimation/ekf.h"
#include "sar_estimation/fusion.h"

namespace sar::estimation {
namespace {

using common::ParamValue;

constexpr double kGyroBias = 0.003;   // [rad/s]
constexpr double kOdomVScale = 1.02;  // wheel odometry measures 2 % too fast
constexpr double kOdomWScale = 1.6;   // and turns 60 % too much (skid steering)
constexpr double kMocapPosStd = 0.0005;
constexpr double kMocapYawStd = 0.002;
constexpr double kMocapLatency = 0.012;  // capture -> arrival: more than one IMU period

// pytest.approx: within rel of the expected value or within abs.
bool approx(double got, double expected, double rel = 1e-6, double abs = 1e-12) {
  return std::abs(got - expected) <= std::max(rel * std::abs(expected), abs);
}

// numpy.allclose.
template <typename A, typename B>
bool allClose(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, double rtol = 1e-5,
              double atol = 1e-8) {
  return ((a - b).array().abs() <= atol + rtol * b.array().abs()).all();
}

const common::ParamSchema& schema() {
  static const common::ParamSchema s = common::ParamSchema::fromYamlFile(SAR_ESTIMATOR_SCHEMA);
  return s;
}

// The node's defaults (its schema) with `overrides`.
EstimatorConfig config(const std::string& source,
                       std::map<std::string, ParamValue> overrides = {}) {
  overrides["localization_source"] = source;
  return configFromParams(schema().resolve(overrides));
}

ProcessNoise noise() { return config("mocap").noise; }

// True (v, w) of a drive pattern: straight, turn in place, arcs.
std::pair<double, double> commands(double t) {
  const double phase = std::fmod(t, 12.0);
  if (phase < 4.0) return {0.35, 0.0};
  if (phase < 6.0) return {0.0, 1.2};
  if (phase < 9.0) return {0.25, 0.4};
  return {0.3, -0.3};
}

struct Event {
  double arrival;
  std::string kind;  // twist, gyro, mocap (the stream)
  Measurement m;
};

// A synthetic run: the true trajectory at 1 kHz and the sensor streams off it, in arrival order.
struct SyntheticRun {
  std::vector<std::pair<double, Pose2>> truth;
  std::vector<Event> events;

  SyntheticRun(double duration_s, uint64_t seed, Pose2 start = {2.0, 1.0, 0.5}) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    const double dt = 0.001;
    Pose2 p = start;
    const int steps = static_cast<int>(duration_s / dt) + 1;
    for (int k = 0; k < steps; ++k) {
      const double t = k * dt;
      const auto [v, w] = commands(t);
      truth.emplace_back(t, p);
      if (k % 20 == 0) {  // 50 Hz wheel odometry twist
        const double sv = 0.005 + 0.02 * std::abs(v), sw = 0.02 + 0.4 * std::abs(w);
        const double nv = 0.003 * normal(rng);
        const double nw = 0.01 * normal(rng);
        events.push_back(
            {t, "twist",
             Measurement::twist(t, v * kOdomVScale + nv, w * kOdomWScale + nw, sv * sv, sw * sw)});
      }
      if (k % 10 == 0) {  // 100 Hz gyro
        const double n = 0.002 * normal(rng);
        events.push_back({t, "gyro", Measurement::gyro(t, w + kGyroBias + n, 0.002 * 0.002)});
      }
      if (k % 10 == 5) {  // 100 Hz mocap, arriving late
        const Eigen::Matrix3d cov =
            Eigen::Vector3d(kMocapPosStd * kMocapPosStd, kMocapPosStd * kMocapPosStd,
                            kMocapYawStd * kMocapYawStd)
                .asDiagonal();
        const double nx = kMocapPosStd * normal(rng);
        const double ny = kMocapPosStd * normal(rng);
        const double nyaw = kMocapYawStd * normal(rng);
        const Pose2 z{p.x + nx, p.y + ny, wrapPi(p.yaw + nyaw)};
        events.push_back({t + kMocapLatency, "mocap", Measurement::pose(t, z, cov)});
      }
      p.x += v * std::cos(p.yaw) * dt;
      p.y += v * std::sin(p.yaw) * dt;
      p.yaw = wrapPi(p.yaw + w * dt);
    }
    std::stable_sort(events.begin(), events.end(),
                     [](const Event& a, const Event& b) { return a.arrival < b.arrival; });
  }

  Pose2 truthAt(double t) const {
    const size_t i = static_cast<size_t>(std::max(0L, std::lround(t / 0.001)));
    return truth[std::min(truth.size() - 1, i)].second;
  }
};

std::vector<Event> byStamp(std::vector<Event> events) {
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.m.stamp < b.m.stamp; });
  return events;
}

// The estimator's input for the event's kind.
Outcome addEvent(Estimator& est, const Event& e) {
  const Measurement& m = e.m;
  if (e.kind == "twist") return est.addTwist(m.stamp, m.z(0), m.z(1), m.R(0, 0), m.R(1, 1));
  if (e.kind == "gyro") return est.addGyro(m.stamp, m.z(0), m.R(0, 0));
  return est.addMocap(m.stamp, {m.z(0), m.z(1), m.z(2)}, m.R);
}

void feed(Estimator& est, const SyntheticRun& run,
          const std::function<bool(double)>& mocap = nullptr,
          const std::function<void(const Output&)>& onOutput = nullptr) {
  for (const Event& e : run.events) {
    if (e.kind != "mocap" || !mocap || mocap(e.m.stamp)) addEvent(est, e);
    if (e.kind != "mocap" && est.outputDue() && onOutput) {
      const std::optional<Output> out = est.output();
      ASSERT_TRUE(out.has_value());
      onOutput(*out);
    }
  }
}

double dist(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }
double yawError(const Pose2& a, const Pose2& b) { return std::abs(wrapPi(a.yaw - b.yaw)); }

std::vector<Output> outputs(Estimator& est, const SyntheticRun& run,
                            const std::function<bool(double)>& mocap = nullptr) {
  std::vector<Output> outs;
  feed(est, run, mocap, [&](const Output& o) { outs.push_back(o); });
  return outs;
}

int64_t replays(const Estimator& est) {
  return est.map()->count("replayed") + est.odom()->count("replayed");
}

TEST(Estimator, WithMocapTheMapPoseTracksTheTruthConsistently) {
  const SyntheticRun run(36.0, 3);
  Estimator est(config("mocap"));
  std::vector<double> errs, nees;
  feed(est, run, nullptr, [&](const Output& out) {
    ASSERT_TRUE(out.map_pose.has_value());
    const Pose2 truth = run.truthAt(out.stamp);
    if (out.stamp > 1.0) {
      errs.push_back(dist(*out.map_pose, truth));
      const Eigen::Vector3d d(out.map_pose->x - truth.x, out.map_pose->y - truth.y,
                              wrapPi(out.map_pose->yaw - truth.yaw));
      const Eigen::Matrix3d cov = out.map_cov.topLeftCorner<3, 3>();
      nees.push_back(d.dot(cov.partialPivLu().solve(d)));
    }
  });
  ASSERT_GT(errs.size(), 1500u);
  const double max_err = *std::max_element(errs.begin(), errs.end());
  EXPECT_LT(max_err, 0.01) << "position error " << max_err << " m";
  // Mean NEES of 3 dof is ~3; up to 9 allowed for the unmodelled systematic odometry errors.
  const double mean_nees = std::accumulate(nees.begin(), nees.end(), 0.0) / nees.size();
  EXPECT_LT(mean_nees, 9.0) << "mean NEES " << mean_nees;
  EXPECT_NEAR(est.gyroBias(), kGyroBias, 0.001);  // observed through the mocap heading
  const BufferedFilter& map = *est.map();
  EXPECT_GT(map.count("pose_applied"), 3000);
  EXPECT_LT(map.count("pose_gated"), 0.01 * map.count("pose_applied"));
  EXPECT_GT(map.count("delayed"), 0);  // the mocap latency reorders the measurements
}

TEST(Estimator, MapOdomComposesTheTwoFiltersAtOneStamp) {
  const SyntheticRun run(10.0, 5);
  Estimator est(config("mocap"));
  const std::vector<Output> outs = outputs(est, run);
  ASSERT_FALSE(outs.empty());
  for (size_t i = 0; i < outs.size(); i += 25) {
    const Output& out = outs[i];
    ASSERT_TRUE(out.map_odom.has_value());
    ASSERT_TRUE(out.map_pose.has_value());
    const Pose2 again = applyPose(*out.map_odom, out.odom_pose);
    EXPECT_NEAR(again.x, out.map_pose->x, 1e-9);
    EXPECT_NEAR(again.y, out.map_pose->y, 1e-9);
    EXPECT_NEAR(wrapPi(again.yaw - out.map_pose->yaw), 0.0, 1e-9);
  }
  // The odom frame starts at the odom origin.
  EXPECT_NEAR(outs[0].odom_pose.x, 0.0, 1e-3);
  EXPECT_NEAR(outs[0].odom_pose.y, 0.0, 1e-3);
  EXPECT_NEAR(outs[0].odom_pose.yaw, 0.0, 1e-3);
  const Pose2 same = composeMapOdom({1.0, 2.0, 0.3}, {1.0, 2.0, 0.3});
  EXPECT_NEAR(same.x, 0.0, 1e-12);
  EXPECT_NEAR(same.y, 0.0, 1e-12);
  EXPECT_NEAR(same.yaw, 0.0, 1e-12);
}

TEST(Estimator, OdomPoseIsContinuousAndDriftsWithoutAbsoluteUpdates) {
  const SyntheticRun run(24.0, 7);
  Estimator est(config("mocap"));
  const std::vector<Output> outs = outputs(est, run);
  ASSERT_GT(outs.size(), 1u);
  // No step longer than the top speed covers in that time plus a millimetre.
  double max_step = 0.0;
  for (size_t i = 1; i < outs.size(); ++i) {
    const double step = dist(outs[i - 1].odom_pose, outs[i].odom_pose);
    const double dt = outs[i].stamp - outs[i - 1].stamp;
    max_step = std::max(max_step, step);
    EXPECT_LE(step, 0.4 * dt + 0.001) << "at " << outs[i].stamp;
  }
  std::printf("largest odom step %.4f m\n", max_step);
  // Dead reckoning: the path differs from the truth (2 % scale), the heading little (gyro).
  const Pose2 start = run.truthAt(0.0);
  double max_drift = 0.0, max_yaw_drift = 0.0;
  for (const Output& o : outs) {
    const Pose2 drift = applyPose(start, o.odom_pose);
    const Pose2 truth = run.truthAt(o.stamp);
    max_drift = std::max(max_drift, dist(drift, truth));
    max_yaw_drift = std::max(max_yaw_drift, yawError(drift, truth));
  }
  EXPECT_GT(max_drift, 0.02);
  // The odometry alone turns 60 % too far: 1.4 rad per turn of this pattern.
  EXPECT_LT(max_yaw_drift, 0.25);
}

TEST(Estimator, GateRejectsAnOutlierAndLeavesTheStateUnchanged) {
  const SyntheticRun run(4.0, 11);
  Estimator est(config("mocap"));
  feed(est, run);
  const double t = est.map()->t() + 0.005;
  PlanarEkf expected = est.map()->ekf();
  expected.predict(t);
  const Pose2 truth = run.truthAt(t);
  const Eigen::Matrix3d cov = Eigen::Vector3d(1e-6, 1e-6, 4e-6).asDiagonal();
  const Outcome gated = est.addMocap(t, {truth.x + 0.5, truth.y, truth.yaw}, cov);
  EXPECT_EQ(gated, Outcome::kGated) << outcomeName(gated);
  for (int i = 0; i < kN; ++i) {  // only the prediction moved it
    EXPECT_NEAR(est.map()->ekf().state()(i), expected.state()(i), 1e-12) << "state " << i;
  }
  const Outcome applied = est.addMocap(t + 0.01, run.truthAt(t + 0.01), cov);
  EXPECT_EQ(applied, Outcome::kApplied) << outcomeName(applied);
}

TEST(Estimator, GateResetsALostFilterAfterGateResetS) {
  Estimator est(config("mocap", {{"gate_reset_s", 1.0}}));
  const Eigen::Matrix3d cov = Eigen::Vector3d(1e-6, 1e-6, 4e-6).asDiagonal();
  for (int k = 0; k < 100; ++k) {
    est.addGyro(k * 0.01, 0.0, 4e-6);
    est.addMocap(k * 0.01, {0.0, 0.0, 0.0}, cov);
  }
  std::vector<Outcome> outcomes;
  for (int k = 100; k < 260; ++k) {  // suddenly reported 3 m away (kidnapped)
    est.addGyro(k * 0.01, 0.0, 4e-6);
    outcomes.push_back(est.addMocap(k * 0.01, {3.0, 0.0, 0.0}, cov));
  }
  EXPECT_EQ(outcomes[0], Outcome::kGated) << outcomeName(outcomes[0]);
  const auto reset = std::find(outcomes.begin(), outcomes.end(), Outcome::kReset);
  ASSERT_NE(reset, outcomes.end());
  EXPECT_NEAR(static_cast<double>(reset - outcomes.begin()), 101.0,
              2.0);  // after 1 s of gated poses
  EXPECT_NEAR(est.map()->ekf().state()(kX), 3.0, 0.01);
}

TEST(Estimator, DropoutIsBridgedWithGrowingCovarianceAndNoJumpOnReturn) {
  const SyntheticRun run(30.0, 13);
  Estimator est(config("mocap"));
  const double gap0 = 12.0, gap1 = 17.0;
  const std::vector<Output> outs =
      outputs(est, run, [&](double t) { return !(gap0 <= t && t < gap1); });
  std::vector<Output> during, after;
  for (const Output& o : outs) {
    if (gap0 < o.stamp && o.stamp < gap1) during.push_back(o);
    if (o.stamp >= gap1) after.push_back(o);
  }
  ASSERT_GT(during.size(), 1u);
  ASSERT_GT(after.size(), 50u);
  std::vector<double> var;
  for (const Output& o : during) var.push_back(o.map_cov(kX, kX) + o.map_cov(kY, kY));
  for (size_t i = 1; i < var.size(); ++i) {  // grows while mocap is missing
    EXPECT_GE(var[i], var[i - 1] * 0.999) << "at " << during[i].stamp;
  }
  EXPECT_GT(var.back(), 20 * var.front());
  // The error at the end of the gap is within 3 sigma of the covariance.
  const Output& last = during.back();
  const double err = dist(*last.map_pose, run.truthAt(last.stamp));
  EXPECT_LT(err, 3 * std::sqrt(var.back())) << err << " vs sigma " << std::sqrt(var.back());
  EXPECT_LT(err, 0.05);
  // When mocap returns, the first accepted pose corrects by about the drift, not more.
  std::vector<Output> around = {last};
  around.insert(around.end(), after.begin(), after.begin() + 50);
  double max_jump = -std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < around.size(); ++i) {
    max_jump = std::max(max_jump, dist(*around[i - 1].map_pose, *around[i].map_pose) -
                                      0.4 * (around[i].stamp - around[i - 1].stamp));
  }
  EXPECT_LT(max_jump, 0.03);
  EXPECT_EQ(est.map()->count("pose_gated"), 0);  // the returning mocap passes the gate
  EXPECT_LT(dist(*after[50].map_pose, run.truthAt(after[50].stamp)), 0.005);
}

TEST(Estimator, DelayedMeasurementsGiveTheSameResultAsInOrder) {
  const SyntheticRun run(6.0, 17);
  Estimator in_order(config("mocap"));
  Estimator delayed(config("mocap", {{"history_s", 0.5}}));
  std::vector<Event> late = run.events;
  for (Event& e : late) {
    if (e.kind == "mocap") e.arrival += 0.08;  // 80 ms late
  }
  std::stable_sort(late.begin(), late.end(),
                   [](const Event& a, const Event& b) { return a.arrival < b.arrival; });
  for (const Event& e : byStamp(run.events)) addEvent(in_order, e);
  for (const Event& e : late) addEvent(delayed, e);
  // Both at the same time: the late run's last mocap came after every other event.
  const std::optional<Output> a = in_order.output(), b = delayed.output();
  ASSERT_TRUE(a && b);
  EXPECT_TRUE(approx(a->stamp, b->stamp)) << a->stamp << " vs " << b->stamp;
  EXPECT_TRUE(allClose(in_order.map()->ekf().state(), delayed.map()->ekf().state(), 1e-5, 1e-9))
      << in_order.map()->ekf().state().transpose() << "\nvs\n"
      << delayed.map()->ekf().state().transpose();
  EXPECT_GT(delayed.map()->count("delayed"), 500);
}

TEST(BufferedFilter, MeasurementsOlderThanTheHistoryAreRejected) {
  BufferedFilter f(PlanarEkf(noise(), 0.0), 0.2);
  for (int k = 0; k < 100; ++k) {
    const Outcome o = f.add(Measurement::twist(k * 0.01, 0.1, 0.0, 1e-4, 1e-4));
    ASSERT_EQ(o, Outcome::kApplied) << k << ": " << outcomeName(o);
  }
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e-4;
  const Outcome recent = f.add(Measurement::pose(0.98 - 0.1, {0.0, 0.0, 0.0}, cov));
  EXPECT_TRUE(recent == Outcome::kApplied || recent == Outcome::kGated) << outcomeName(recent);
  const Outcome old = f.add(Measurement::pose(0.5, {0.0, 0.0, 0.0}, cov));
  EXPECT_EQ(old, Outcome::kTooOld) << outcomeName(old);
  EXPECT_EQ(f.count("too_old"), 1);
}

TEST(Estimator, SourcesOwnMapOdomAndWithoutMocapTheMapIsTheOdomOrigin) {
  const SyntheticRun run(5.0, 19);
  for (const std::string source : {"mocap", "none", "slam"}) {
    Estimator est(config(source));
    const std::vector<Output> outs = outputs(est, run, [](double) { return false; });
    EXPECT_GT(outs.size(), 200u) << source;
    for (const Output& o : outs) {
      if (source == "slam") {
        EXPECT_FALSE(o.map_odom.has_value()) << source;
      } else {
        ASSERT_TRUE(o.map_odom.has_value()) << source;
        EXPECT_NEAR(o.map_odom->x, 0.0, 1e-9) << source;
        EXPECT_NEAR(o.map_odom->y, 0.0, 1e-9) << source;
        EXPECT_NEAR(o.map_odom->yaw, 0.0, 1e-9) << source;
      }
    }
  }
  try {
    schema().resolve({{"localization_source", "gps"}});
    ADD_FAILURE() << "localization_source gps was accepted";
  } catch (const common::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("localization_source"), std::string::npos) << e.what();
  }
}

TEST(PlanarEkf, PoseUpdateIsAKalmanUpdateOnThePoseRows) {
  PlanarEkf ekf(noise(), 0.0, State::Zero(), Cov::Identity());
  const UpdateResult res = ekf.updatePose({1.0, -1.0, M_PI - 0.1}, Eigen::Matrix3d::Identity());
  EXPECT_TRUE(res.accepted);
  const double d2 = 0.5 * (1 + 1 + (M_PI - 0.1) * (M_PI - 0.1));
  EXPECT_TRUE(approx(res.mahalanobis2, d2)) << res.mahalanobis2 << " vs " << d2;
  EXPECT_TRUE(approx(ekf.state()(kX), 0.5)) << ekf.state()(kX);
  EXPECT_TRUE(approx(ekf.state()(kY), -0.5)) << ekf.state()(kY);
  EXPECT_TRUE(approx(ekf.cov()(kX, kX), 0.5)) << ekf.cov()(kX, kX);
  EXPECT_EQ(ekf.state()(kBg), 0.0);
  // A yaw innovation is wrapped: from pi - 0.05, a measurement of -pi + 0.05 is 0.1 away.
  State s = State::Zero();
  s(kYaw) = M_PI - 0.05;
  PlanarEkf ekf2(noise(), 0.0, s);
  ekf2.updatePose({0.0, 0.0, -M_PI + 0.05}, Eigen::Matrix3d::Identity());
  EXPECT_LT(std::abs(wrapPi(ekf2.state()(kYaw) - M_PI)), 0.051);
}

TEST(Estimator, AClockThatGoesBackStartsTheFiltersOver) {
  const SyntheticRun run(8.0, 23);
  Estimator est(config("mocap"));
  feed(est, run);
  EXPECT_EQ(est.restarts(), 0);
  EXPECT_GT(est.map()->t(), 7.9);
  est.addGyro(0.0, 0.0, 4e-6);  // the simulator restarted: stamps from 0 again
  EXPECT_EQ(est.restarts(), 1);
  ASSERT_NE(est.odom(), nullptr);
  ASSERT_NE(est.map(), nullptr);
  EXPECT_EQ(est.odom()->t(), 0.0);
  EXPECT_FALSE(est.map()->poseInitialised());
  const std::optional<Output> out = est.output();
  ASSERT_TRUE(out.has_value());
  EXPECT_EQ(out->odom_pose.x, 0.0);
  EXPECT_EQ(out->odom_pose.y, 0.0);
  EXPECT_EQ(out->odom_pose.yaw, 0.0);
}

using Strings = std::vector<std::string>;

TEST(StampOrder, ReleasesInStampOrderWhatEveryLiveStreamHasPassed) {
  StampOrder<std::string> order(0.1);
  order.push("imu", 0.00, "i0");
  EXPECT_EQ(order.popReady(), Strings{"i0"});  // the only stream so far
  order.push("odom", 0.005, "o0");
  order.push("imu", 0.01, "i1");
  order.push("imu", 0.02, "i2");
  EXPECT_EQ(order.popReady(), Strings{"o0"});  // odom's period is not known: waited for
  order.push("odom", 0.027, "o1");             // period 22 ms: the next not before 0.0435
  EXPECT_EQ(order.popReady(), (Strings{"i1", "i2", "o1"}));  // imu's next not before 0.0275
  // A stream that stalls holds the others back by window_s at most.
  for (int k = 3; k < 13; ++k) order.push("imu", k * 0.01, "i" + std::to_string(k));
  EXPECT_EQ(order.popReady(), (Strings{"i3", "i4"}));
  EXPECT_EQ(order.size(), 8u);
  order.push("imu", 0.13, "i13");  // odom's 0.027 is now more than 0.1 s old
  Strings expected;
  for (int k = 5; k < 14; ++k) expected.push_back("i" + std::to_string(k));
  EXPECT_EQ(order.popReady(), expected);
  order.push("odom", 0.135, "o2");  // back, with the period it had
  EXPECT_EQ(order.popReady(), Strings{"o2"});
  order.push("imu", 0.16, "i16");  // imu's two lost samples are no period
  EXPECT_EQ(order.popReady(), Strings{});
  EXPECT_EQ(order.size(), 1u);
  order.push("odom", 0.157, "o3");
  EXPECT_EQ(order.popReady(), (Strings{"o3", "i16"}));
  // A clock that went back releases everything held.
  order.push("odom", 9.99, "b");
  EXPECT_EQ(order.popReady(), Strings{"b"});  // imu is not live
  order.push("imu", 10.03, "a");
  EXPECT_EQ(order.popReady(), Strings{});  // odom's next is due at 10.012
  EXPECT_EQ(order.size(), 1u);
  order.push("odom", 1.0, "new");
  EXPECT_EQ(order.popReady(), (Strings{"a", "new"}));
  EXPECT_EQ(order.size(), 0u);
  order.push("imu", 1.005, "held");
  EXPECT_EQ(order.popReady(), Strings{});
  EXPECT_EQ(order.releaseAll(), Strings{"held"});
}

// Each stream delivered in bursts of 0.2 s, one stream after the other (three subscription
// threads of a loaded process): through StampOrder nothing is replayed and the filters end where
// the in-order run ends.
TEST(StampOrder, BurstsOfThreadsAreFusedWithoutReplays) {
  const SyntheticRun run(6.0, 29);
  Estimator in_order(config("mocap")), bursty(config("mocap")), direct(config("mocap"));
  const std::vector<Event> events = byStamp(run.events);
  for (const Event& e : events) addEvent(in_order, e);
  const Strings streams = {"mocap", "gyro", "twist"};
  // (burst, stream, stamp); the first 0.2 s in stamp order
  auto burstKey = [&](const Event& e) {
    const int b = static_cast<int>(e.m.stamp / 0.2);
    const auto stream = std::find(streams.begin(), streams.end(), e.kind) - streams.begin();
    return std::make_tuple(b, b ? stream : 0, e.m.stamp);
  };
  std::vector<Event> bursts = events;
  std::stable_sort(bursts.begin(), bursts.end(),
                   [&](const Event& a, const Event& b) { return burstKey(a) < burstKey(b); });
  StampOrder<Measurement> order(0.5);
  for (const Event& e : bursts) {
    order.push(e.kind, e.m.stamp, e.m);
    for (const Measurement& m : order.popReady()) bursty.add(m);
  }
  for (const Measurement& m : order.releaseAll()) bursty.add(m);
  EXPECT_TRUE(allClose(in_order.map()->ekf().state(), bursty.map()->ekf().state(), 1e-5, 1e-9));
  EXPECT_TRUE(allClose(in_order.odom()->ekf().state(), bursty.odom()->ekf().state(), 1e-5, 1e-9));
  for (const Event& e : bursts) addEvent(direct, e);
  std::printf("replays through StampOrder %lld, fused on arrival %lld\n",
              static_cast<long long>(replays(bursty)), static_cast<long long>(replays(direct)));
  EXPECT_EQ(replays(bursty), 0);
  EXPECT_GT(replays(direct), 10000);
}

struct Reference {
  State s;
  Cov P;
  double d2;
};

// The textbook Kalman update, Joseph form, of z = H s + noise(R); angle rows' innovations wrapped.
Reference matrixUpdate(const PlanarEkf& ekf, const Eigen::VectorXd& z, const Eigen::MatrixXd& H,
                       const Eigen::MatrixXd& R, const std::vector<int>& angle_rows = {}) {
  const Eigen::VectorXd s0 = ekf.state();
  const Eigen::MatrixXd P = ekf.cov();
  Eigen::VectorXd innov = z - H * s0;
  for (int i : angle_rows) innov(i) = wrapPi(innov(i));
  const Eigen::MatrixXd S_inv = (H * P * H.transpose() + R).inverse();
  const Eigen::MatrixXd K = P * H.transpose() * S_inv;
  State s = s0 + K * innov;
  s(kYaw) = wrapPi(s(kYaw));
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(kN, kN) - K * H;
  const Cov P1 = A * P * A.transpose() + K * R * K.transpose();
  return {s, P1, innov.dot(S_inv * innov)};
}

// A measurement matrix of the state's rows: each entry the row's {index: coefficient}.
Eigen::MatrixXd rows(const std::vector<std::vector<std::pair<int, double>>>& entries) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(entries.size()), kN);
  for (size_t i = 0; i < entries.size(); ++i) {
    for (const auto& [k, c] : entries[i]) H(static_cast<Eigen::Index>(i), k) = c;
  }
  return H;
}

// Prediction F P F^T + Q, scalar updates and the pose update (Joseph form) against the textbook
// matrix form on random states and covariances; the covariance stays exactly symmetric.
TEST(PlanarEkf, PredictionAndUpdatesEqualTheTextbookMatrixForm) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const ProcessNoise q = noise();
  const State scale = (State() << 1.0, 1.0, 2.0, 0.3, 0.5, 0.01).finished();
  std::optional<PlanarEkf> last;
  for (int trial = 0; trial < 50; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    State s0;
    for (int i = 0; i < kN; ++i) s0(i) = normal(rng) * scale(i);
    Cov a;
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j) a(i, j) = normal(rng);
    const Cov P0 = a * a.transpose() * 0.01 + Cov::Identity() * 1e-4;
    PlanarEkf ekf(q, 0.0, s0, P0);
    const double dt = uniform(0.001, 0.05);
    ekf.predict(dt);
    const double yaw = s0(kYaw), v = s0(kV), w = s0(kW);
    Cov F = Cov::Identity();
    F(kX, kYaw) = -v * std::sin(yaw) * dt;
    F(kX, kV) = std::cos(yaw) * dt;
    F(kY, kYaw) = v * std::cos(yaw) * dt;
    F(kY, kV) = std::sin(yaw) * dt;
    F(kYaw, kW) = dt;
    State qd;
    qd << q.slip_var_per_m * std::abs(v) * dt + q.pose_var * dt,
        q.slip_var_per_m * std::abs(v) * dt + q.pose_var * dt,
        q.slip_yaw_var_per_rad * std::abs(w) * dt + q.yaw_var * dt, q.accel_var * dt,
        q.ang_accel_var * dt, q.gyro_bias_var * dt;
    const Cov Q = qd.asDiagonal();
    State expect_s = s0;
    expect_s(kX) += v * std::cos(yaw) * dt;
    expect_s(kY) += v * std::sin(yaw) * dt;
    expect_s(kYaw) = wrapPi(expect_s(kYaw) + w * dt);
    EXPECT_TRUE(allClose(ekf.state(), expect_s, 1e-12, 1e-14))
        << ekf.state().transpose() << "\nvs\n"
        << expect_s.transpose();
    const Cov expect_P = F * P0 * F.transpose() + Q;
    EXPECT_TRUE(allClose(ekf.cov(), expect_P, 1e-10, 1e-15)) << ekf.cov() << "\nvs\n" << expect_P;
    EXPECT_TRUE(ekf.cov() == ekf.cov().transpose());

    const std::vector<std::pair<Row, Eigen::MatrixXd>> scalars = {
        {gyroRow(), rows({{{kW, 1.0}, {kBg, 1.0}}})}, {speedRow(), rows({{{kV, 1.0}}})}};
    for (const auto& [h, H] : scalars) {
      const double z = normal(rng), r = uniform(1e-6, 1e-2);
      const Reference ref =
          matrixUpdate(ekf, Eigen::VectorXd::Constant(1, z), H, Eigen::MatrixXd::Constant(1, 1, r));
      ekf.updateScalar(z, h, r);
      EXPECT_TRUE(allClose(ekf.state(), ref.s, 1e-9, 1e-12)) << ekf.state().transpose() << "\nvs\n"
                                                             << ref.s.transpose();
      EXPECT_TRUE(allClose(ekf.cov(), ref.P, 1e-8, 1e-13)) << ekf.cov() << "\nvs\n" << ref.P;
      EXPECT_TRUE(ekf.cov() == ekf.cov().transpose());
    }

    const double zx = normal(rng), zy = normal(rng);
    const Eigen::Vector3d z(zx, zy, uniform(-3.1, 3.1));
    Eigen::Matrix3d b;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) b(i, j) = normal(rng);
    const Eigen::Matrix3d R = b * b.transpose() * 1e-4 + Eigen::Matrix3d::Identity() * 1e-6;
    const Reference ref =
        matrixUpdate(ekf, z, rows({{{kX, 1.0}}, {{kY, 1.0}}, {{kYaw, 1.0}}}), R, {2});
    const UpdateResult got = ekf.updatePose(z, R);
    EXPECT_TRUE(got.accepted);
    EXPECT_TRUE(approx(got.mahalanobis2, ref.d2, 1e-9)) << got.mahalanobis2 << " vs " << ref.d2;
    EXPECT_TRUE(allClose(ekf.state(), ref.s, 1e-9, 1e-12)) << ekf.state().transpose() << "\nvs\n"
                                                           << ref.s.transpose();
    EXPECT_TRUE(allClose(ekf.cov(), ref.P, 1e-7, 1e-13)) << ekf.cov() << "\nvs\n" << ref.P;
    EXPECT_TRUE(ekf.cov() == ekf.cov().transpose());
    last = ekf;
  }
  // The gate: a pose far outside the covariance changes nothing.
  PlanarEkf& ekf = *last;
  const PlanarEkf before = ekf;
  const UpdateResult res =
      ekf.updatePose({before.state()(kX) + 100.0, before.state()(kY), before.state()(kYaw)},
                     Eigen::Matrix3d::Identity(), 9.0);
  EXPECT_FALSE(res.accepted);
  EXPECT_TRUE(ekf.state() == before.state());
  EXPECT_TRUE(ekf.cov() == before.cov());
}

}  // namespace
}  // namespace sar::estimation
