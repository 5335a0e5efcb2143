/**
 * @file estimator.h
 * @brief The interface every state estimator of the package implements, so the fusion nodelet
 * and the offline runner drive any of them (dead-reckoning baselines, static fusion, adaptive
 * fusion) through the same calls.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// Health state machine of one sensor (Eq. 8 thresholds move it along).
enum class SensorState : std::uint8_t { Healthy = 0, Degraded = 1, Failed = 2, Recovering = 3 };

/// Estimator mode: normal fusion, some sensor degraded, or conservative propagation only.
enum class FusionMode : std::uint8_t { Normal = 0, Degraded = 1, Conservative = 2 };

/// What the estimator currently thinks of one sensor (published on sensor_weights/health).
struct SensorStatus {
  std::string sensor_id;
  SensorKind kind = SensorKind::Odometry;
  double weight = 1.0;              ///< w_i (1 = plain inverse-covariance weighting)
  double score = 0.0;               ///< S_i, smoothed
  double score_mahalanobis = 0.0;
  double score_entropy = 0.0;
  double score_failure = 0.0;
  double mutual_information = 0.0;  ///< [nats]
  /// The least information a healthy sensor shows, from the covariances [nats] (-1: not known).
  double mutual_information_floor = -1.0;
  double complexity_beta = 0.0;
  bool gated = false;               ///< last measurement rejected by the innovation gate
  SensorState state = SensorState::Healthy;
  double health = 0.0;              ///< h
  double std_term = 0.0;
  double innovation_rate_term = 0.0;
  double dropout_term = 0.0;
  int dropouts = 0;
  int accepted = 0;                 ///< measurements used so far
  int rejected = 0;                 ///< measurements refused (bad input or gated)
  double last_stamp = -1.0;         ///< [s]
};

/// Snapshot of the estimator for outputs and logs.
struct FusionStatus {
  double t = 0.0;
  FusionMode mode = FusionMode::Normal;
  std::vector<SensorStatus> sensors;
};

/// Base class of the estimators. Inputs arrive in time order per source; an input the
/// estimator refuses returns false with the reason in @p why and leaves the state untouched.
class Estimator {
 public:
  virtual ~Estimator() = default;

  /// Sets the state at a known time (e.g. from ground truth in evaluations).
  virtual void setInitialState(const NavState& state) = 0;
  /// One IMU sample, already expressed in the body frame.
  virtual bool addImu(const ImuSample& sample, std::string* why) = 0;
  /// One front-end or odometry measurement (body frame).
  virtual bool addMeasurement(const SensorMeasurement& m, std::string* why) = 0;
  /// True once the estimator has an initialised state.
  virtual bool hasState() const = 0;
  /// The latest state (IMU rate when the IMU is used).
  virtual NavState state() const = 0;
  /// 6x6 covariance of the latest pose (x y z rx ry rz).
  virtual Mat6 poseCovariance() const = 0;
  /// Per-sensor weights and health, and the mode.
  virtual FusionStatus status() const = 0;
  /// A short name for logs and result tables.
  virtual std::string name() const = 0;
};

/// The entry of @p id in @p status, appended (with @p kind) when there is none yet.
SensorStatus& statusEntry(FusionStatus& status, const std::string& id, SensorKind kind);

const char* sensorStateName(SensorState s);
const char* fusionModeName(FusionMode m);

/// What a user should be warned of in @p status: each degraded or failed sensor ("lidar
/// failed") and conservative propagation, joined by "; "; empty when there is nothing (a
/// recovering sensor is back in the fusion and is not an alert). The fusion nodelet's
/// /diagnostics entry is WARN with this text when it is not empty.
std::string statusAlerts(const FusionStatus& status);

}  // namespace core
}  // namespace dynamic_fusion_slam
