#include "sar_estimation/fusion.h"

#include <iomanip>
#include <sstream>

namespace sar::estimation {

Measurement Measurement::twist(double stamp, double v, double w, double var_v, double var_w) {
  Measurement m;
  m.stamp = stamp;
  m.kind = Kind::kTwist;
  m.z << v, w, 0.0;
  m.R(0, 0) = var_v;
  m.R(1, 1) = var_w;
  return m;
}

Measurement Measurement::gyro(double stamp, double wz, double var) {
  Measurement m;
  m.stamp = stamp;
  m.kind = Kind::kGyro;
  m.z(0) = wz;
  m.R(0, 0) = var;
  return m;
}

Measurement Measurement::pose(double stamp, const Pose2& p, const Eigen::Matrix3d& cov) {
  Measurement m;
  m.stamp = stamp;
  m.kind = Kind::kPose;
  m.z << p.x, p.y, p.yaw;
  m.R = cov;
  return m;
}

const char* kindName(Measurement::Kind kind) {
  switch (kind) {
    case Measurement::Kind::kTwist:
      return "twist";
    case Measurement::Kind::kGyro:
      return "gyro";
    case Measurement::Kind::kPose:
      return "pose";
  }
  return "?";
}

const char* outcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::kApplied:
      return "applied";
    case Outcome::kGated:
      return "gated";
    case Outcome::kTooOld:
      return "too_old";
    case Outcome::kInitialised:
      return "initialised";
    case Outcome::kReset:
      return "reset";
    case Outcome::kUnused:
      return "unused";
  }
  return "?";
}

// ------------------------------------------------------------------------------ BufferedFilter
BufferedFilter::BufferedFilter(const PlanarEkf& ekf, double history_s, double pose_gate_chi2,
                               double gate_reset_s, bool pose_initialised)
    : ekf_(ekf),
      history_s_(history_s),
      pose_gate_chi2_(pose_gate_chi2),
      gate_reset_s_(gate_reset_s),
      pose_initialised_(pose_initialised),
      base_(ekf),
      base_pose_initialised_(pose_initialised) {}

int64_t BufferedFilter::count(const std::string& name) const {
  auto it = counts_.find(name);
  return it == counts_.end() ? 0 : it->second;
}

Outcome BufferedFilter::add(const Measurement& m) {
  if (m.stamp < base_.t()) {
    ++counts_["too_old"];
    return Outcome::kTooOld;
  }
  if (m.stamp >= ekf_.t()) {
    const Outcome out = apply(m, false);
    record(m);
    prune();
    return out;
  }
  // delayed: roll back to the state before m.stamp, apply m, replay what came after it (each
  // later entry's state is rewritten in place)
  const auto i =
      static_cast<size_t>(std::upper_bound(hist_.begin(), hist_.end(), m.stamp,
                                           [](double t, const Entry& e) { return t < e.m.stamp; }) -
                          hist_.begin());
  const Entry* before = i > 0 ? &hist_[i - 1] : nullptr;
  ekf_ = before ? before->after : base_;
  pose_initialised_ = before ? before->pose_initialised : base_pose_initialised_;
  const Outcome out = apply(m, false);
  hist_.insert(hist_.begin() + static_cast<std::ptrdiff_t>(i), {m, ekf_, pose_initialised_});
  for (size_t k = i + 1; k < hist_.size(); ++k) {
    apply(hist_[k].m, true);
    hist_[k].after = ekf_;
    hist_[k].pose_initialised = pose_initialised_;
  }
  ++counts_["delayed"];
  counts_["replayed"] += static_cast<int64_t>(hist_.size() - i - 1);
  return out;
}

Outcome BufferedFilter::apply(const Measurement& m, bool replay) {
  ekf_.predict(m.stamp);
  if (m.kind == Measurement::Kind::kPose && !pose_initialised_) {  // the first pose: taken as it is
    ekf_.setPose({m.z(0), m.z(1), m.z(2)}, m.R);
    pose_initialised_ = true;
    last_pose_stamp_ = m.stamp;
    if (!replay) ++counts_["pose_initialised"];
    return Outcome::kInitialised;
  }
  Outcome out = Outcome::kApplied;
  switch (m.kind) {
    case Measurement::Kind::kGyro:
      ekf_.updateScalar(m.z(0), gyroRow(), m.R(0, 0));
      break;
    case Measurement::Kind::kTwist:  // R diagonal: two scalar updates
      ekf_.updateScalar(m.z(0), speedRow(), m.R(0, 0));
      ekf_.updateScalar(m.z(1), yawRateRow(), m.R(1, 1));
      break;
    case Measurement::Kind::kPose: {
      const UpdateResult res = ekf_.updatePose(m.z, m.R, pose_gate_chi2_);
      if (res.accepted) {
        gated_since_.reset();
        last_pose_stamp_ = last_pose_stamp_ ? std::max(*last_pose_stamp_, m.stamp) : m.stamp;
      } else {
        out = Outcome::kGated;
        if (!gated_since_) {
          gated_since_ = m.stamp;
        } else if (gate_reset_s_ > 0.0 && m.stamp - *gated_since_ > gate_reset_s_) {
          ekf_.setPose({m.z(0), m.z(1), m.z(2)}, m.R);
          gated_since_.reset();
          last_pose_stamp_ = m.stamp;
          out = Outcome::kReset;
        }
      }
      break;
    }
  }
  if (!replay) ++counts_[std::string(kindName(m.kind)) + "_" + outcomeName(out)];
  return out;
}

void BufferedFilter::prune() {
  const double cut = ekf_.t() - history_s_;
  while (!hist_.empty() && hist_.front().m.stamp < cut) {
    base_ = hist_.front().after;
    base_pose_initialised_ = hist_.front().pose_initialised;
    hist_.pop_front();
  }
}

// ------------------------------------------------------------------------------ Estimator
EstimatorConfig configFromParams(const common::ParamValues& p) {
  EstimatorConfig c;
  const std::string source = p.getString("localization_source");
  if (source == "mocap") {
    c.source = LocalizationSource::kMocap;
  } else if (source == "slam") {
    c.source = LocalizationSource::kSlam;
  } else if (source == "none") {
    c.source = LocalizationSource::kNone;
  } else {
    throw p.error("localization_source", "'" + source + "' is not one of mocap, slam, none");
  }
  c.noise.accel_var = p.getDouble("accel_var");
  c.noise.ang_accel_var = p.getDouble("ang_accel_var");
  c.noise.gyro_bias_var = p.getDouble("gyro_bias_var");
  c.noise.slip_var_per_m = p.getDouble("slip_var_per_m");
  c.noise.slip_yaw_var_per_rad = p.getDouble("slip_yaw_var_per_rad");
  c.noise.pose_var = p.getDouble("pose_var");
  c.noise.yaw_var = p.getDouble("yaw_var");
  c.history_s = p.getDouble("history_s");
  c.mocap_gate_chi2 = p.getDouble("mocap_gate_chi2");
  c.gate_reset_s = p.getDouble("gate_reset_s");
  c.publish_rate_hz = p.getDouble("publish_rate_hz");
  c.init_speed_var = p.getDouble("init_speed_var");
  c.init_bias_var = p.getDouble("init_bias_var");
  c.odom_yaw_rate_min_std = p.getDouble("odom_yaw_rate_min_std");
  c.gyro_min_std = p.getDouble("gyro_min_std");
  c.mocap_min_position_std = p.getDouble("mocap_min_position_std");
  c.mocap_min_yaw_std = p.getDouble("mocap_min_yaw_std");
  return c;
}

void Estimator::start(double t) {
  last_output_ = -std::numeric_limits<double>::infinity();
  const EstimatorConfig& c = cfg_;
  State d;
  d << c.init_pose_var, c.init_pose_var, c.init_pose_var, c.init_speed_var, c.init_speed_var,
      c.init_bias_var;
  const Cov cov = d.asDiagonal();
  odom_.emplace(PlanarEkf(c.noise, t, State::Zero(), cov), c.history_s);
  map_.reset();
  if (c.source == LocalizationSource::kMocap) {
    // until the first motion-capture pose the map is anchored at the odom origin
    map_.emplace(PlanarEkf(c.noise, t, State::Zero(), cov), c.history_s, c.mocap_gate_chi2,
                 c.gate_reset_s, false);
  }
}

Outcome Estimator::add(const Measurement& raw) {
  Measurement m = raw;
  const EstimatorConfig& c = cfg_;
  switch (m.kind) {
    case Measurement::Kind::kTwist:
      m.R(0, 0) = std::max(m.R(0, 0), 1e-8);
      m.R(1, 1) = std::max(m.R(1, 1), c.odom_yaw_rate_min_std * c.odom_yaw_rate_min_std);
      break;
    case Measurement::Kind::kGyro:
      m.R(0, 0) = std::max(m.R(0, 0), c.gyro_min_std * c.gyro_min_std);
      break;
    case Measurement::Kind::kPose: {
      if (!map_) return Outcome::kUnused;
      const double pos = c.mocap_min_position_std * c.mocap_min_position_std;
      m.R(0, 0) = std::max(m.R(0, 0), pos);
      m.R(1, 1) = std::max(m.R(1, 1), pos);
      m.R(2, 2) = std::max(m.R(2, 2), c.mocap_min_yaw_std * c.mocap_min_yaw_std);
      break;
    }
  }
  if (odom_ && m.stamp < odom_->t() - std::max(kClockJumpS, 2.0 * c.history_s)) {
    odom_.reset();  // the clock went back (simulator or bag restarted): start over
    map_.reset();
    ++restarts_;
  }
  if (!odom_) start(m.stamp);
  if (m.kind == Measurement::Kind::kPose) return map_ ? map_->add(m) : Outcome::kUnused;
  const Outcome out = odom_->add(m);
  if (map_) map_->add(m);
  return out;
}

bool Estimator::outputDue() const {
  return odom_ && odom_->t() - last_output_ >= 1.0 / cfg_.publish_rate_hz - 1e-6;
}

std::optional<Output> Estimator::output() {
  if (!odom_) return std::nullopt;
  Output out;
  out.stamp = map_ ? std::max(odom_->t(), map_->t()) : odom_->t();
  PlanarEkf odom = odom_->ekf();
  odom.predict(out.stamp);
  out.odom_pose = odom.pose();
  out.v = odom.state()(kV);
  out.w = odom.state()(kW);
  out.odom_cov = odom.cov();
  if (map_) {
    PlanarEkf mp = map_->ekf();
    mp.predict(out.stamp);
    out.map_pose = mp.pose();
    out.map_cov = mp.cov();
    out.map_odom = composeMapOdom(*out.map_pose, out.odom_pose);
  } else if (cfg_.source == LocalizationSource::kNone) {
    out.map_odom = Pose2{};
  }
  last_output_ = odom_->t();
  return out;
}

double Estimator::gyroBias() const {
  const BufferedFilter* f = map_ && map_->poseInitialised() ? &*map_ : odom_ ? &*odom_ : nullptr;
  return f ? f->ekf().state()(kBg) : 0.0;
}

std::string Estimator::stats() const {
  std::ostringstream s;
  const char* sep = "";
  for (const auto& [name, f] : {std::pair{"odom", odom()}, std::pair{"map", map()}}) {
    if (!f) continue;
    s << sep << name << " {";
    const char* comma = "";
    for (const auto& [key, n] : f->counts()) {
      s << comma << key << ": " << n;
      comma = ", ";
    }
    s << "}";
    sep = "; ";
  }
  if (map_ && map_->lastPoseStamp()) {
    s << sep << "mocap_age_s " << std::fixed << std::setprecision(3)
      << map_->t() - *map_->lastPoseStamp();
  }
  return s.str();
}

}  // namespace sar::estimation
