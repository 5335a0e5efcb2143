#include "dynamic_fusion_slam/core/sim/imu_simulator.h"

#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

ImuSimulator::ImuSimulator(const ImuOptions& options, const Pose3& T_base_imu, std::uint64_t seed)
    : options_(options),
      T_base_imu_(T_base_imu),
      rng_(seed),
      gyro_bias_(options.initial_gyro_bias),
      accel_bias_(options.initial_accel_bias) {}

ImuSample ImuSimulator::ideal(const TrajectoryState& s, const Pose3& T_base_imu) {
  const Mat3 R_wb = s.T_world_base.linear();
  const Mat3 R_bi = T_base_imu.linear();
  const Vec3 r = T_base_imu.translation();
  const Vec3& w = s.angular_velocity;
  const Vec3& al = s.angular_acceleration;
  const Vec3 a_imu = s.acceleration + R_wb * (al.cross(r) + w.cross(w.cross(r)));
  const Vec3 g_w(0.0, 0.0, -kGravity);
  ImuSample out;
  out.t = s.t;
  out.accel = (R_wb * R_bi).transpose() * (a_imu - g_w);
  out.gyro = R_bi.transpose() * w;
  return out;
}

Vec3 ImuSimulator::gaussian3() { return Vec3(normal_(rng_), normal_(rng_), normal_(rng_)); }

ImuSample ImuSimulator::sample(const TrajectoryState& s, double noise_scale, const Vec3& extra_gyro_bias,
                               const Vec3& extra_accel_bias) {
  ImuSample out = ideal(s, T_base_imu_);
  const double sq_rate = std::sqrt(options_.rate);
  const double sq_dt = 1.0 / sq_rate;
  out.gyro += gyro_bias_ + extra_gyro_bias + noise_scale * options_.gyro_noise_density * sq_rate * gaussian3();
  out.accel += accel_bias_ + extra_accel_bias + noise_scale * options_.accel_noise_density * sq_rate * gaussian3();
  gyro_bias_ += options_.gyro_bias_walk * sq_dt * gaussian3();
  accel_bias_ += options_.accel_bias_walk * sq_dt * gaussian3();
  return out;
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
