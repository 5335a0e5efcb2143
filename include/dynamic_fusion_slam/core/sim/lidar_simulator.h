/**
 * @file lidar_simulator.h
 * @brief Spinning multi-ring LiDAR by ray casting, with motion distortion like a raw driver.
 *
 * Ring i has elevation min + i * (max - min) / (rings - 1); column j has azimuth
 * 2*pi*j/columns (counter-clockwise from the LiDAR x axis) and fires at
 * t_start + j / (rate * columns); ring i of a column fires ring_firing_interval * i later.
 * With motion_distortion each return is cast from the sensor pose at its own firing time and,
 * like a raw driver, expressed in the sensor frame at that same firing time (no deskew: a
 * moving sensor's sweep is distorted by up to speed * sweep time, and deskew with the true
 * motion restores the geometry). Without it every ray is cast from the pose at t_start.
 * Intensity = 255 * reflectivity *
 * (0.25 + 0.75 |cos(incidence)|) + noise, clamped to [0, 255].
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/sim_trajectory.h"
#include "dynamic_fusion_slam/core/sim/sim_types.h"
#include "dynamic_fusion_slam/core/sim/world.h"

#include <functional>
#include <random>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

/// Per-sweep effects of faults.
struct LidarEffects {
  double fog_visibility = 0.0;  ///< > 0: fog; returns beyond are lost, spurious near returns
  double noise_scale = 1.0;     ///< multiplies range noise
};

class LidarSimulator {
 public:
  LidarSimulator(const LidarOptions& options, const Pose3& T_base_lidar, std::uint64_t seed);

  /// One sweep starting at t_start; pose_at(t) gives T_world_base.
  LidarScan scan(const World& world, const std::function<Pose3(double)>& pose_at, double t_start,
                 const LidarEffects& effects = LidarEffects());
  /// Convenience overload using a trajectory.
  LidarScan scan(const World& world, const SimTrajectory& trajectory, double t_start,
                 const LidarEffects& effects = LidarEffects());

  double ringElevation(int ring) const;  ///< [rad]
  double columnAzimuth(int column) const;  ///< [rad]
  double columnTime(int column) const { return column / (options_.rate * options_.columns); }
  const LidarOptions& options() const { return options_; }

 private:
  LidarOptions options_;
  Pose3 T_base_lidar_;
  std::mt19937_64 rng_;
  std::vector<Vec3> ring_dirs_;  ///< (cos el, 0, sin el) per ring before the azimuth rotation
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
