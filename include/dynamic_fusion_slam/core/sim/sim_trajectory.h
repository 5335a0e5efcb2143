/**
 * @file sim_trajectory.h
 * @brief Smooth (C-infinity) 6-DoF ground-truth trajectories with exact derivatives, and the
 * smooth ground-height function the ground profile follows.
 *
 * Position channels are sums of sinusoids (plus a linear term for the `line` shape); the
 * attitude is ZYX Euler (yaw about world z, then pitch, then roll) with yaw equal to the
 * horizontal heading of the velocity (+ a wobble for the handheld profile). The body frame
 * is base_link (x forward, y left, z up).
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/sim_types.h"

#include <cstdint>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

/// a * sin(omega * t + phase).
struct Sinusoid {
  double amplitude = 0.0;
  double omega = 0.0;  ///< [rad/s]
  double phase = 0.0;  ///< [rad]
};

/// offset + slope * t + sum of sinusoids; derivative(t, k) gives the k-th derivative (k <= 3).
struct SinusoidSum {
  double offset = 0.0;
  double slope = 0.0;
  std::vector<Sinusoid> terms;
  double derivative(double t, int order) const;
};

/// Smooth ground height z = h(x, y) [m]: a sum of plane waves (flat when empty).
class GroundSurface {
 public:
  struct Wave {
    double amplitude = 0.0, kx = 0.0, ky = 0.0, phase = 0.0;
  };
  GroundSurface() = default;
  explicit GroundSurface(std::vector<Wave> waves) : waves_(std::move(waves)) {}
  /// Random rolling terrain (3 waves, wavelengths 25..60 m, total amplitude <= amplitude).
  static GroundSurface rolling(double amplitude, std::uint64_t seed);
  double height(double x, double y) const;
  Eigen::Vector2d gradient(double x, double y) const;
  Eigen::Matrix2d hessian(double x, double y) const;
  bool flat() const { return waves_.empty(); }

 private:
  std::vector<Wave> waves_;
};

class SimTrajectory {
 public:
  /// Builds the channels from the options; wobble phases come from the seed.
  SimTrajectory(const TrajectoryOptions& options, const GroundSurface& ground, std::uint64_t seed);
  /// Exact state at time t [s] (any t, also negative or past the duration).
  TrajectoryState state(double t) const;
  Pose3 pose(double t) const { return state(t).T_world_base; }
  /// Loop period [s] (infinity for the line shape).
  double period() const { return period_; }
  const TrajectoryOptions& options() const { return options_; }
  /// Base positions sampled every dt over [t0, t1] (for keeping obstacles away from the path).
  std::vector<Vec3> samplePositions(double t0, double t1, double dt) const;

 private:
  TrajectoryOptions options_;
  GroundSurface ground_;
  SinusoidSum x_, y_, z_, roll_, pitch_, yaw_offset_;
  double period_ = 0.0;
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
