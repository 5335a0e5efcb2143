/**
 * @file fault_mode.h
 * @brief Fault-tolerant mode decision, conservative propagation and limited re-anchoring.
 *
 * **What each sensor observes** (observedTranslation, the table): the fusion's danger is the
 * translation, which the IMU alone only double-integrates (rotation drifts slowly with the
 * gyro and roll/pitch are held by gravity), so observability is judged on the three body-
 * frame translation directions of the relative motion:
 *
 * | sensor                         | observes (translation of the relative motion)          |
 * |--------------------------------|--------------------------------------------------------|
 * | IMU                            | nothing absolute over time                             |
 * | LiDAR, stereo, RGB-D, odometry | all three directions (wheel odometry: the planar motion |
 * |                                | with the vehicle's zero-vertical-velocity constraint)  |
 * | any of them with degeneracy >  | the plane orthogonal to degenerate_direction           |
 * |   degeneracy_threshold         |   (nothing when no direction is given)                 |
 * | Failed or disabled sensor      | nothing                                                |
 *
 * Each row is an orthogonal projector P_i (3x3, body frame). The observed subspace is spanned
 * by the eigenvectors of sum_i P_i with eigenvalue >= kObservedEigenvalue.
 *
 * **Mode** (decideFusionMode): Conservative when the observed subspace has rank < 3 (and fault
 * tolerance is enabled); otherwise Degraded when any enabled sensor is not Healthy or is
 * degenerate; otherwise Normal. Disabled: never Conservative.
 *
 * **Conservative propagation**: the estimator keeps integrating the IMU with the biases held
 * and adds a motion prior on the unobserved directions: the world velocity decays there,
 * v' = v - (1 - exp(-decay dt)) P v. The prior is an assumption, not information: the
 * position/velocity covariance is propagated with the accelerometer white noise and the
 * velocity correction the prior made is added to the velocity covariance (delta_v delta_v^T),
 * so the covariance only grows ("honestly").
 *
 * **Re-anchoring** on leaving Conservative: the correction delta the first fused measurement
 * asks for is limited to reanchor_sigma standard deviations of the pre-correction covariance:
 * with m = sqrt(delta^T Sigma^-1 delta), applied = delta * min(1, k / m); the rest is returned
 * for the estimator to apply over the following steps.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"
#include "dynamic_fusion_slam/core/fusion/estimator.h"
#include "dynamic_fusion_slam/core/types.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// Eigenvalue of sum_i P_i above which a direction counts as observed (two degenerate
/// directions ~18 degrees apart still observe the direction between them).
constexpr double kObservedEigenvalue = 0.05;

/// Options of the fault-tolerance functions (the fault_tolerance tab of cfg/Fusion.cfg).
struct FaultModeOptions {
  bool enabled = true;
  double degraded_inflation = 4.0;   ///< covariance scale of a Degraded or Recovering sensor
  double velocity_decay = 0.2;       ///< [1/s]
  double reanchor_sigma = 3.0;       ///< [standard deviations]
  double degeneracy_threshold = 0.5; ///< above: the sensor observes a subspace
  /// Consecutive non-conservative decisions needed to leave Conservative (1: leave at once,
  /// the health state machine's recovery_frames being the hysteresis).
  int conservative_exit_frames = 1;

  static FaultModeOptions from(const AdaptiveFusionOptions& o);
  std::string validate() const;  ///< empty when valid
};

/// One sensor as the mode decision sees it.
struct SensorObservability {
  std::string sensor_id;
  SensorKind kind = SensorKind::Odometry;
  SensorState state = SensorState::Healthy;
  bool enabled = true;
  double degeneracy = 0.0;                   ///< of its latest measurement, 0..1
  Vec3 degenerate_direction = Vec3::Zero();  ///< body frame; zero if none
};

/// The projector of the table above.
Mat3 observedTranslation(const SensorObservability& s, const FaultModeOptions& o);

struct ModeDecision {
  FusionMode mode = FusionMode::Normal;
  int observed_rank = 0;                       ///< observed translation directions, 0..3
  Mat3 unobserved = Mat3::Identity();          ///< projector on the unobserved directions (body)
  std::string reason;                          ///< for diagnostics
};

ModeDecision decideFusionMode(const std::vector<SensorObservability>& sensors,
                              const FaultModeOptions& o);

/// Factor on a sensor's measurement covariance: 1 Healthy, degraded_inflation Degraded or
/// Recovering, +inf Failed (do not fuse). Disabled: 1 whatever the state.
double sensorCovarianceScale(SensorState state, const FaultModeOptions& o);

/// v' = v - (1 - exp(-decay dt)) P v (P: unobserved projector in the velocity's frame).
Vec3 decayVelocity(const Vec3& v, const Mat3& unobserved, double decay, double dt);

struct ConservativeStep {
  Vec3 velocity = Vec3::Zero();                ///< after the motion prior [m/s]
  Vec3 velocity_correction = Vec3::Zero();     ///< v' - v
  Mat6 covariance = Mat6::Identity();          ///< (position, velocity) after dt
};

/**
 * One conservative step of the motion prior and the covariance (position, velocity; same
 * frame as @p velocity, e.g. world, and @p unobserved rotated into it: R P_body R^T):
 * cov' = F cov F^T + sigma_a^2 [[dt^3/3, dt^2/2], [dt^2/2, dt]] (x) I3 + blkdiag(0, dv dv^T),
 * F = [[I, dt I], [0, I]]; @p accel_noise_density in m/s^2/sqrt(Hz). dt <= 0 or non-finite
 * input: returned unchanged.
 */
ConservativeStep conservativePropagate(const Vec3& velocity, const Mat6& cov_pv,
                                       const Mat3& unobserved, double decay,
                                       double accel_noise_density, double dt);

/**
 * The mode over time: enters Conservative at once, leaves it after conservative_exit_frames
 * consecutive non-conservative decisions, and flags the step that leaves it so the estimator
 * limits that correction with limitReanchoring().
 */
class ModeTracker {
 public:
  explicit ModeTracker(const FaultModeOptions& o = FaultModeOptions()) : options_(o) {}
  /// Feeds one decision; returns the mode in force.
  FusionMode update(const ModeDecision& d);
  FusionMode mode() const { return mode_; }
  /// True after the update that left Conservative (until the next update).
  bool reanchor() const { return reanchor_; }
  void reset() { mode_ = FusionMode::Normal; reanchor_ = false; exit_count_ = 0; }
  void setOptions(const FaultModeOptions& o) { options_ = o; }

 private:
  FaultModeOptions options_;
  FusionMode mode_ = FusionMode::Normal;
  bool reanchor_ = false;
  int exit_count_ = 0;
};

struct LimitedCorrection {
  Eigen::VectorXd applied;    ///< the part to apply now
  Eigen::VectorXd remaining;  ///< delta - applied
  double mahalanobis = 0.0;   ///< m of the full delta [standard deviations]
  double scale = 1.0;         ///< applied = scale * delta
  bool limited = false;
  bool valid = true;          ///< false: bad input, nothing applied
};

/// Limits @p delta to @p max_sigma standard deviations of @p covariance (see the file
/// comment). Invalid covariance (non-finite, not PD, size mismatch) or non-finite delta:
/// applied = 0, remaining = delta (zeros if non-finite), valid = false.
LimitedCorrection limitReanchoring(const Eigen::VectorXd& delta, const Eigen::MatrixXd& covariance,
                                   double max_sigma);

}  // namespace core
}  // namespace dynamic_fusion_slam
