/**
 * @file imu_simulator.h
 * @brief IMU samples from the exact trajectory derivatives (REP-145 conventions).
 *
 * Specific force f = R_wi^T (a_imu_w - g_w) with g_w = (0, 0, -kGravity), where a_imu_w is
 * the acceleration of the IMU origin (lever arm of T_base_imu honoured:
 * a_imu = a_base + R_wb (alpha x r + omega x (omega x r))). Gyro = IMU-frame angular rate.
 * Noise: discrete white noise sigma_d = density * sqrt(rate); bias random walk
 * b_{k+1} = b_k + walk * sqrt(dt) * N(0, 1).
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/sim_types.h"

#include <random>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

class ImuSimulator {
 public:
  ImuSimulator(const ImuOptions& options, const Pose3& T_base_imu, std::uint64_t seed);

  /// Noise-free, bias-free sample of the IMU at the state's time.
  static ImuSample ideal(const TrajectoryState& state, const Pose3& T_base_imu);

  /// Noisy sample; advances the bias random walk by one period (1/rate).
  /// noise_scale multiplies the white noise (noise-burst fault); extra biases are added on
  /// top of the random-walk biases (bias-jump fault).
  ImuSample sample(const TrajectoryState& state, double noise_scale = 1.0,
                   const Vec3& extra_gyro_bias = Vec3::Zero(), const Vec3& extra_accel_bias = Vec3::Zero());

  const Vec3& gyroBias() const { return gyro_bias_; }
  const Vec3& accelBias() const { return accel_bias_; }

 private:
  Vec3 gaussian3();

  ImuOptions options_;
  Pose3 T_base_imu_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Vec3 gyro_bias_;
  Vec3 accel_bias_;
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
