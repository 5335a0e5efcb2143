/**
 * @file wheel_odometry_simulator.h
 * @brief Non-holonomic wheel odometry: forward speed with a slowly varying slip scale
 * error and white noise, yaw rate with white noise, integrated in the plane (odom frame).
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/sim_types.h"

#include <random>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

class WheelOdometrySimulator {
 public:
  WheelOdometrySimulator(const WheelOptions& options, std::uint64_t seed);
  /// Measurement at the state's time; integrates the pose from the previous call
  /// (the first call only initialises: pose = identity).
  WheelOdom sample(const TrajectoryState& state, double noise_scale = 1.0);

 private:
  WheelOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double slip_state_ = 0.0;
  bool initialised_ = false;
  double last_t_ = 0.0, last_v_ = 0.0, last_w_ = 0.0;
  double x_ = 0.0, y_ = 0.0, yaw_ = 0.0;
  double var_xy_ = 0.0, var_yaw_ = 0.0;
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
