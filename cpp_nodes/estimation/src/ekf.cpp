#include "sar_estimation/ekf.h"

#include <Eigen/LU>
#include <limits>

namespace sar::estimation {

Pose2 applyPose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrapPi(a.yaw + b.yaw)};
}

Pose2 composeMapOdom(const Pose2& map_pose, const Pose2& odom_pose) {
  const double th = wrapPi(map_pose.yaw - odom_pose.yaw);
  const double c = std::cos(th), s = std::sin(th);
  return {map_pose.x - (c * odom_pose.x - s * odom_pose.y),
          map_pose.y - (s * odom_pose.x + c * odom_pose.y), th};
}

namespace {
Row unitRow(int i) {
  Row h = Row::Zero();
  h(i) = 1.0;
  return h;
}
}  // namespace

Row speedRow() { return unitRow(kV); }
Row yawRateRow() { return unitRow(kW); }
Row gyroRow() {
  Row h = unitRow(kW);
  h(kBg) = 1.0;
  return h;
}

void PlanarEkf::predict(double t) {
  const double dt = t - t_;
  if (!(dt > 0.0)) return;
  const double yaw = s_(kYaw), v = s_(kV), w = s_(kW);
  const double c = std::cos(yaw), sn = std::sin(yaw);
  s_(kX) += v * c * dt;
  s_(kY) += v * sn * dt;
  s_(kYaw) = wrapPi(yaw + w * dt);
  Cov F = Cov::Identity();
  F(kX, kYaw) = -v * sn * dt;
  F(kX, kV) = c * dt;
  F(kY, kYaw) = v * c * dt;
  F(kY, kV) = sn * dt;
  F(kYaw, kW) = dt;
  const double pos_var = noise_.slip_var_per_m * std::abs(v) * dt + noise_.pose_var * dt;
  State q;
  q << pos_var, pos_var, noise_.slip_yaw_var_per_rad * std::abs(w) * dt + noise_.yaw_var * dt,
      noise_.accel_var * dt, noise_.ang_accel_var * dt, noise_.gyro_bias_var * dt;
  P_ = F * P_ * F.transpose();
  P_.diagonal() += q;
  symmetrize();
  t_ = t;
}

UpdateResult PlanarEkf::updatePose(const Eigen::Vector3d& z, const Eigen::Matrix3d& R,
                                   double gate_chi2) {
  Eigen::Vector3d innov = z - s_.head<3>();
  innov(2) = wrapPi(innov(2));
  const Eigen::Matrix3d S = P_.topLeftCorner<3, 3>() + R;
  Eigen::Matrix3d S_inv;
  bool invertible = false;
  double det = 0.0;
  S.computeInverseAndDetWithCheck(S_inv, det, invertible, 0.0);
  if (!invertible || !std::isfinite(det)) return {false, std::numeric_limits<double>::infinity()};
  const double d2 = innov.dot(S_inv * innov);
  if (!std::isfinite(d2) || (gate_chi2 > 0.0 && d2 > gate_chi2)) return {false, d2};
  const Eigen::Matrix<double, kN, 3> K = P_.leftCols<3>() * S_inv;  // P H^T S^-1
  s_ += K * innov;
  s_(kYaw) = wrapPi(s_(kYaw));
  // Joseph form (I - K H) P (I - K H)^T + K R K^T, H = [I3 0]
  Cov A = Cov::Identity();
  A.leftCols<3>() -= K;
  P_ = A * P_ * A.transpose() + K * R * K.transpose();
  symmetrize();
  return {true, d2};
}

void PlanarEkf::updateScalar(double z, const Row& h, double r) {
  const State pht = P_ * h.transpose();
  const double S = h.dot(pht) + r;
  if (!(S > 0.0)) return;
  s_ += pht * ((z - h.dot(s_)) / S);
  s_(kYaw) = wrapPi(s_(kYaw));
  P_ -= pht * pht.transpose() / S;
  symmetrize();
}

void PlanarEkf::setPose(const Pose2& pose, const Eigen::Matrix3d& cov) {
  s_(kX) = pose.x;
  s_(kY) = pose.y;
  s_(kYaw) = wrapPi(pose.yaw);
  P_.topRows<3>().setZero();
  P_.leftCols<3>().setZero();
  P_.topLeftCorner<3, 3>() = cov;
  symmetrize();
}

}  // namespace sar::estimation
