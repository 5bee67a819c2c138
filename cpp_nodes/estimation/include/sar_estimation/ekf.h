// A planar extended Kalman filter for a skid-steer ground robot (TR 5.2.2). No ROS.
//
// State s = [x, y, yaw, v, w, b_g]: position [m] and heading [rad] of base_link in the filter's
// world frame (odom or map), forward speed v [m/s] and yaw rate w [rad/s] in base_link, and the
// constant bias b_g [rad/s] of the gyro's z axis (the simulated and real MEMS gyros have one; the
// motion capture's heading and the standstill odometry make it observable).
//
// Motion model (unicycle, constant velocity, the model of robot_localization's 2D mode):
//   x' = x + v cos(yaw) dt,  y' = y + v sin(yaw) dt,  yaw' = yaw + w dt,  v' = v,  w' = w,  b' = b
// driven by white noise: accelerations (var per second), the gyro bias' random walk, and slip
// that grows with the distance driven (var per metre, as wheel odometry's error grows, Borenstein
// & Feng 1996) and with the angle turned (var per radian).
//
// Every measurement this Rover has is linear in the state, so the update is a plain Kalman update
// on rows of the state: wheel odometry twist z = [v, w], gyro z = w + b_g, pose z = [x, y, yaw].
// Only the prediction is linearised. Innovations of angles are wrapped to [-pi, pi).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace sar::estimation {

constexpr int kX = 0, kY = 1, kYaw = 2, kV = 3, kW = 4, kBg = 5;
constexpr int kN = 6;

using State = Eigen::Matrix<double, kN, 1>;
using Cov = Eigen::Matrix<double, kN, kN>;
using Row = Eigen::Matrix<double, 1, kN>;  // a scalar measurement's row of the state

// [-pi, pi), as the Python side's sar_common.frames.wrap_pi.
inline double wrapPi(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

// A planar pose (x, y, yaw).
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

// a · b: b expressed in a's parent frame.
Pose2 applyPose(const Pose2& a, const Pose2& b);
// map_T_odom = map_T_base · (odom_T_base)^-1.
Pose2 composeMapOdom(const Pose2& map_pose, const Pose2& odom_pose);

// Process noise densities of the motion model; values and reasons in the node's schema
// (cpp_nodes/estimation/config/state_estimator.yaml).
struct ProcessNoise {
  double accel_var = 0.0;       // forward acceleration [(m/s^2)^2 s]: var(v) grows by this * dt
  double ang_accel_var = 0.0;   // angular acceleration [(rad/s^2)^2 s]
  double gyro_bias_var = 0.0;   // bias random walk [(rad/s)^2 / s]
  double slip_var_per_m = 0.0;  // position variance per metre driven [m^2/m], along and across
  double slip_yaw_var_per_rad = 0.0;  // heading variance per radian turned [rad^2/rad]
  double pose_var = 0.0;              // position variance per second, always [m^2/s] (keeps P > 0)
  double yaw_var = 0.0;               // heading variance per second, always [rad^2/s]
};

struct UpdateResult {
  bool accepted = false;
  double mahalanobis2 = 0.0;
};

// The measurement rows of the scalar measurements.
Row speedRow();    // wheel odometry's v
Row yawRateRow();  // wheel odometry's w
Row gyroRow();     // the gyro: w + b_g

class PlanarEkf {
 public:
  PlanarEkf(const ProcessNoise& noise, double t, const State& s = State::Zero(),
            const Cov& P = Cov::Identity())
      : noise_(noise), t_(t), s_(s), P_(P) {}

  double t() const { return t_; }
  const State& state() const { return s_; }
  const Cov& cov() const { return P_; }
  Pose2 pose() const { return {s_(kX), s_(kY), s_(kYaw)}; }

  // Moves the filter forward to time t [s]: F P F^T + Q. A t in the past leaves it unchanged
  // (the caller replays history for delayed measurements, see BufferedFilter).
  void predict(double t);

  // Kalman update with a pose z = [x, y, yaw] and its covariance R, the yaw innovation wrapped,
  // in Joseph form (it stays symmetric positive definite with near-exact measurements: mocap).
  // With gate_chi2 > 0 a pose whose innovation's squared Mahalanobis distance exceeds it is
  // rejected and changes nothing.
  UpdateResult updatePose(const Eigen::Vector3d& z, const Eigen::Matrix3d& R,
                          double gate_chi2 = 0.0);

  // Kalman update with one scalar z = h s + noise(r), no gate: P - (P h^T)(P h^T)^T / S.
  void updateScalar(double z, const Row& h, double r);

  // Resets the pose to a measurement (initialisation, or after the filter was lost): its
  // covariance from the measurement, no correlation with the other states.
  void setPose(const Pose2& pose, const Eigen::Matrix3d& cov);

 private:
  void symmetrize() { P_ = 0.5 * (P_ + P_.transpose()).eval(); }

  ProcessNoise noise_;
  double t_;
  State s_;
  Cov P_;
};

}  // namespace sar::estimation
