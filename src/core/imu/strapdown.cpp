#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <cmath>

namespace dynamic_fusion_slam {
namespace core {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Mat3 expSO3(const Vec3& w) {
  const double theta = w.norm();
  const Mat3 W = skew(w);
  if (theta < 1e-8) return Mat3::Identity() + W + 0.5 * W * W;
  return Mat3::Identity() + std::sin(theta) / theta * W +
         (1.0 - std::cos(theta)) / (theta * theta) * W * W;
}

Vec3 logSO3(const Mat3& R) {
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  double angle = aa.angle();
  Vec3 axis = aa.axis();
  if (angle > M_PI) {
    angle = 2.0 * M_PI - angle;
    axis = -axis;
  }
  return angle * axis;
}

bool strapdownStep(NavState& state, const ImuSample& a, const ImuSample& b) {
  const double dt = b.t - a.t;
  if (!(dt > 0.0) || !a.gyro.allFinite() || !a.accel.allFinite() || !b.gyro.allFinite() ||
      !b.accel.allFinite()) {
    return false;
  }
  const Vec3 g(0.0, 0.0, -kGravity);
  const Mat3 R0 = state.pose.linear();
  const Vec3 w = 0.5 * (a.gyro + b.gyro) - state.gyro_bias;
  const Mat3 R1 = R0 * expSO3(w * dt);
  const Vec3 acc0 = R0 * (a.accel - state.accel_bias) + g;
  const Vec3 acc1 = R1 * (b.accel - state.accel_bias) + g;
  const Vec3 acc = 0.5 * (acc0 + acc1);
  state.pose.translation() += state.velocity * dt + 0.5 * acc * dt * dt;
  state.velocity += acc * dt;
  // Re-orthonormalise through the quaternion to keep R on SO(3).
  state.pose.linear() = Eigen::Quaterniond(R1).normalized().toRotationMatrix();
  state.t = b.t;
  return true;
}

bool initialiseAtRest(const std::vector<ImuSample>& samples, NavState& state, double max_rate,
                      std::string* why) {
  if (samples.size() < 10) {
    if (why) *why = "fewer than 10 IMU samples";
    return false;
  }
  const double n = static_cast<double>(samples.size());
  Vec3 f = Vec3::Zero();
  Vec3 w = Vec3::Zero();
  for (const auto& s : samples) {
    f += s.accel;
    w += s.gyro;
  }
  f /= n;
  w /= n;
  double f_var = 0.0;
  double w_var = 0.0;
  for (const auto& s : samples) {
    f_var += (s.accel - f).squaredNorm();
    w_var += (s.gyro - w).squaredNorm();
  }
  f_var /= n;
  w_var /= n;
  if (!f.allFinite() || !w.allFinite() || std::abs(f.norm() - kGravity) > 0.5) {
    if (why) *why = "mean specific force is not ~g: not at rest";
    return false;
  }
  // At rest the samples scatter only by noise; a constant gyro offset is bias, not motion.
  if (std::sqrt(w_var) > max_rate || std::sqrt(f_var) > 0.5) {
    if (why) *why = "IMU samples vary too much: not at rest";
    return false;
  }
  if (w.norm() > 0.2) {
    if (why) *why = "mean angular rate above any plausible gyro bias: not at rest";
    return false;
  }
  // Rotation taking the measured "up" (specific force direction) onto world z.
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(f.normalized(), Vec3::UnitZ());
  state.pose.linear() = q.toRotationMatrix();
  state.gyro_bias = w;
  state.velocity.setZero();
  state.t = samples.back().t;
  return true;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
