#include "dynamic_fusion_slam/core/sim/wheel_odometry_simulator.h"

#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

namespace {
constexpr double kSlipTimeConstant = 2.0;  // [s]
}

WheelOdometrySimulator::WheelOdometrySimulator(const WheelOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed) {}

WheelOdom WheelOdometrySimulator::sample(const TrajectoryState& s, double noise_scale) {
  const Vec3 v_body = s.T_world_base.linear().transpose() * s.velocity;
  const double dt = initialised_ ? s.t - last_t_ : 0.0;
  if (dt > 0.0) {
    const double a = std::exp(-dt / kSlipTimeConstant);
    slip_state_ = a * slip_state_ + std::sqrt(1.0 - a * a) * options_.slip * normal_(rng_);
  }
  const double v = v_body.x() * (1.0 + slip_state_) + noise_scale * options_.linear_noise * normal_(rng_);
  const double w = s.angular_velocity.z() + noise_scale * options_.angular_noise * normal_(rng_);
  if (dt > 0.0) {
    // Midpoint integration of the planar unicycle model.
    const double vm = 0.5 * (v + last_v_), wm = 0.5 * (w + last_w_);
    const double yaw_mid = yaw_ + 0.5 * wm * dt;
    x_ += vm * std::cos(yaw_mid) * dt;
    y_ += vm * std::sin(yaw_mid) * dt;
    yaw_ += wm * dt;
    const double sv = options_.linear_noise * options_.linear_noise + std::pow(options_.slip * vm, 2);
    var_xy_ += sv * dt * dt + 1e-6 * dt;
    var_yaw_ += options_.angular_noise * options_.angular_noise * dt * dt + 1e-7 * dt;
  }
  initialised_ = true;
  last_t_ = s.t;
  last_v_ = v;
  last_w_ = w;

  WheelOdom out;
  out.stamp = s.t;
  out.linear_velocity = Vec3(v, 0.0, 0.0);
  out.angular_velocity = Vec3(0.0, 0.0, w);
  out.T_odom_base.setIdentity();
  out.T_odom_base.linear() = Eigen::AngleAxisd(yaw_, Vec3::UnitZ()).toRotationMatrix();
  out.T_odom_base.translation() = Vec3(x_, y_, 0.0);
  out.pose_covariance = Mat6::Zero();
  out.pose_covariance.diagonal() << var_xy_ + 1e-6, var_xy_ + 1e-6, 1e3, 1e3, 1e3, var_yaw_ + 1e-6;
  const double sv = options_.linear_noise * options_.linear_noise + std::pow(options_.slip * v, 2) + 1e-6;
  out.twist_covariance = Mat6::Zero();
  out.twist_covariance.diagonal() << sv, 1e-3, 1e-3, 1e3, 1e3, options_.angular_noise * options_.angular_noise + 1e-6;
  return out;
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
