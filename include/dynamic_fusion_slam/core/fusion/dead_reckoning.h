/**
 * @file dead_reckoning.h
 * @brief Dead-reckoning baselines: IMU strapdown, odometry composition, and IMU attitude with
 * odometry translation. They are the references the adaptive fusion is compared against and
 * the estimator the package runs before any fusion is configured.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/estimator.h"
#include "dynamic_fusion_slam/core/fusion/input_checks.h"

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

struct DeadReckoningOptions {
  enum class Source { Imu, Odometry, ImuOdometry };
  Source source = Source::ImuOdometry;
  /// Sensor whose relative measurements are composed (empty: the first relative sensor seen).
  std::string odometry_sensor;
  /// IMU samples averaged for the at-rest initialisation when no initial state is given.
  int init_samples = 100;
  /// Position random walk added per metre travelled [m^2/m] and per second [m^2/s].
  double position_noise_per_metre = 1e-3;
  double position_noise_per_second = 1e-4;
  /// Returns an empty string when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Parses "imu", "odometry" or "imu_odometry"; false on anything else.
bool parseDeadReckoningSource(const std::string& text, DeadReckoningOptions::Source& out);

class DeadReckoning : public Estimator {
 public:
  explicit DeadReckoning(const DeadReckoningOptions& options);

  void setInitialState(const NavState& state) override;
  bool addImu(const ImuSample& sample, std::string* why) override;
  bool addMeasurement(const SensorMeasurement& m, std::string* why) override;
  bool hasState() const override { return initialised_; }
  NavState state() const override { return state_; }
  Mat6 poseCovariance() const override { return covariance_; }
  FusionStatus status() const override { return status_; }
  std::string name() const override;

 private:
  SensorStatus& statusOf(const std::string& id, SensorKind kind);
  void tryInitialiseFromImu();

  DeadReckoningOptions options_;
  StampGuard stamps_;
  NavState state_;
  Mat6 covariance_ = Mat6::Identity() * 1e-6;
  bool initialised_ = false;
  bool have_last_imu_ = false;
  ImuSample last_imu_;
  std::vector<ImuSample> init_buffer_;
  std::string odometry_sensor_;
  FusionStatus status_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
