/**
 * @file simulator.h
 * @brief The simulator driver: builds trajectory, world and sensors from a scenario and
 * streams every message, in order of availability, into a SimSink.
 *
 * Availability order: IMU, wheel, ground truth and camera messages are available at their
 * stamp; a LiDAR sweep [t, t + 1/rate) becomes available at its end (its stamp is the sweep
 * start, as with a raw driver). Ties keep the order ground truth, IMU, wheel, LiDAR, camera.
 * Stamps are simulation seconds from 0 (plus the shift of an active time_offset fault).
 * Deterministic: everything derives from scenario.seed; no global RNG.
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/camera_renderer.h"
#include "dynamic_fusion_slam/core/sim/fault_schedule.h"
#include "dynamic_fusion_slam/core/sim/imu_simulator.h"
#include "dynamic_fusion_slam/core/sim/lidar_simulator.h"
#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/sim_trajectory.h"
#include "dynamic_fusion_slam/core/sim/sim_types.h"
#include "dynamic_fusion_slam/core/sim/wheel_odometry_simulator.h"
#include "dynamic_fusion_slam/core/sim/world.h"

#include <future>
#include <memory>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

/// Receives the simulated stream; override what you need.
class SimSink {
 public:
  virtual ~SimSink() = default;
  virtual void onImu(const ImuSample& /*sample*/) {}
  virtual void onLidar(const LidarScan& /*scan*/) {}
  virtual void onStereo(const StereoFrame& /*frame*/) {}
  virtual void onRgbd(const RgbdFrame& /*frame*/) {}
  virtual void onWheelOdom(const WheelOdom& /*odom*/) {}
  /// True state of base_link in world (= map) and the IMU's true current biases.
  virtual void onGroundTruth(const NavState& /*state*/) {}
};

/// Message counts of one run.
struct SimStats {
  std::size_t imu = 0, lidar = 0, stereo = 0, rgbd = 0, wheel = 0, ground_truth = 0;
  double lidar_seconds = 0.0, camera_seconds = 0.0;  ///< wall time spent casting / rendering
};

class Simulator {
 public:
  /// Validates the scenario (throws std::runtime_error) and builds the world.
  explicit Simulator(const ScenarioOptions& scenario);

  /// Stream [0, duration] into the sink. Can be called once per Simulator (sensor RNGs and
  /// bias walks advance); build a new Simulator for an identical second run.
  SimStats run(SimSink& sink);

  /// Exact ground truth (biases as of the last IMU sample produced).
  NavState groundTruth(double t) const;

  /// Fault-free single products at time t (tests, benchmarks); advance the sensor RNGs.
  LidarScan lidarScan(double t_start);
  StereoFrame stereoFrame(double t, double exposure_factor = 1.0);
  RgbdFrame rgbdFrame(double t, double exposure_factor = 1.0);

  const ScenarioOptions& scenario() const { return scenario_; }
  const SensorRig& rig() const { return rig_; }
  const World& world() const { return *world_; }
  const SimTrajectory& trajectory() const { return *trajectory_; }
  const FaultSchedule& faults() const { return faults_; }

 private:
  void processCamera(double t, SimSink& sink, SimStats& stats);
  void processLidar(double t0, SimSink& sink, SimStats& stats);
  /// Start casting the sweep starting at t0 on a worker thread (overlaps camera rendering).
  void launchLidar(double t0);
  LidarScan castSweep(double t0);
  double timeOffset(const std::string& sensor, double t) const;

  ScenarioOptions scenario_;
  SensorRig rig_;
  GroundSurface ground_;
  std::unique_ptr<SimTrajectory> trajectory_;
  std::unique_ptr<World> world_;
  FaultSchedule faults_;
  ImuSimulator imu_;
  LidarSimulator lidar_;
  CameraRenderer camera_;
  WheelOdometrySimulator wheel_;
  std::mt19937_64 depth_rng_;
  StereoFrame last_stereo_;
  RgbdFrame last_rgbd_;
  LidarScan last_scan_;
  bool have_last_camera_ = false, have_last_scan_ = false;
  std::future<LidarScan> pending_scan_;  ///< sweep being cast in the background
  double pending_t0_ = -1.0;
  double pending_seconds_ = 0.0;
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
