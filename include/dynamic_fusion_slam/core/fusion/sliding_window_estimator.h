/**
 * @file sliding_window_estimator.h
 * @brief The adaptive multi-sensor estimator of the paper: a Ceres sliding-window graph
 * (Eq. 1) over keyframe nodes (pose, velocity, IMU biases; graph_node.h) with
 *
 * - IMU preintegration factors between consecutive nodes (or a constant-velocity motion model
 *   where the IMU is not used or has a gap);
 * - one relative-pose factor per front-end measurement (LiDAR, stereo, RGB-D) between the
 *   nodes at its t_start and t_end (a start older than the window uses the marginalised
 *   node's pose as a constant anchor), absolute pose factors for absolute measurements;
 * - odometry (wheels, `odom_in`) composed between consecutive nodes (odometry_buffer.h), one
 *   factor per pair;
 * - the marginalisation prior (marginalization.h) when the oldest node leaves the window;
 * - every residual whitened, under the robust loss of Eq. 4 scaled by the sensor's weight of
 *   Eq. 2; the decisions per measurement from SensorAssessment (gate, health, complexity,
 *   mutual information, fault mode); the innovation covariance from the unscented transform
 *   of the IMU dynamics (Eq. 5; the linearised propagation when it is switched off).
 *
 * Nodes are created at the t_end of every front-end measurement (stamps within
 * node_merge_tolerance share a node), at the end of odometry increments when no node came for
 * odometry_node_interval, and at IMU stamps when no node came for imu_node_interval (so the
 * window keeps moving, e.g. in conservative mode). A measurement whose t_end the IMU does not
 * cover yet waits (at most max_imu_wait of newer input time). Each accepted measurement
 * triggers one solve with the time budget of the options; state() is the newest node
 * propagated with the IMU samples after it (IMU rate).
 *
 * LiDAR, stereo and RGB-D increments are chained (measurement_chain.h): the factor spans from the
 * chain's anchor node (in the window, or marginalised: then a constant anchor) to the current
 * node.
 *
 * Conservative mode (the sensors left cannot observe the translation): new node pairs get the
 * velocity-decay prior on the unobserved directions and a stiffer bias random walk (bias
 * hold); on leaving it, the first fused measurement's covariance is scaled so that its
 * innovation is at most reanchor_sigma standard deviations (limitReanchoring's rule), and the
 * rest of the correction comes over the next steps.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"
#include "dynamic_fusion_slam/core/fusion/estimator.h"
#include "dynamic_fusion_slam/core/fusion/graph_factors.h"
#include "dynamic_fusion_slam/core/fusion/input_checks.h"
#include "dynamic_fusion_slam/core/fusion/measurement_chain.h"
#include "dynamic_fusion_slam/core/fusion/sensor_assessment.h"
#include "dynamic_fusion_slam/core/imu/imu_filter.h"
#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"

#include <memory>
#include <set>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

struct SlidingWindowOptions {
  AdaptiveFusionOptions adaptive;      ///< cfg/Fusion.cfg (window_size, solver budget, ...)
  PreintegrationOptions imu;           ///< noise model of the IMU
  /// Use the IMU (false: single-modality runs of an exteroceptive sensor or odometry).
  bool use_imu = true;
  /// Sensor ids fused; empty: every sensor seen. Others are counted and ignored.
  std::set<std::string> sensors;
  double node_merge_tolerance = 2e-3;  ///< [s]
  double odometry_node_interval = 0.1; ///< [s]
  /// Scale of the odometry increments' stated covariances (> 0; 1: as the driver states them).
  /// Their errors are not independent (a wheel slip lasts; bench_fusion prints the composed
  /// odometry's NEES), which the composition between keyframes assumes.
  double odometry_covariance_scale = 1.0;
  double imu_node_interval = 0.2;      ///< [s]
  double max_imu_wait = 0.2;           ///< [s]
  /// A measurement ending later than this after the newest input (IMU or measurement) is
  /// refused [s].
  double max_future = 1.0;
  double anchor_history = 60.0;        ///< [s] of marginalised poses kept for anchors
  /// The covariances count the uncertainty of the marginalised poses chains are anchored to
  /// (GraphOptions::anchor_uncertainty).
  bool anchor_uncertainty = true;
  int init_samples = 100;              ///< at-rest IMU initialisation without setInitialState
  MotionModelSigmas motion;
  /// Prior of the first node (standard deviations).
  double init_sigma_position = 1e-3;   ///< [m]
  double init_sigma_yaw = 1e-3;        ///< [rad]
  double init_sigma_tilt = 1e-2;       ///< [rad]
  double init_sigma_velocity = 0.1;    ///< [m/s] (at rest, or setInitialState)
  /// Velocity sigma when the IMU initialisation finds the robot moving (zero velocity is then
  /// only a guess the first measurements must be able to overrule) [m/s].
  double moving_init_sigma_velocity = 3.0;
  double init_sigma_gyro_bias = 1e-2;  ///< [rad/s]
  double init_sigma_accel_bias = 0.1;  ///< [m/s^2]
  /// Information scale on the bias drift of IMU factors in conservative mode (bias hold).
  double conservative_bias_hold = 100.0;
  /// Inflate the IMU factors by (measured / nominal white noise)^2 of the IMU filter.
  bool adapt_imu_noise = true;
  /// Chaining of LiDAR / visual increments into measurements from an anchor (see
  /// measurement_chain.h; its stamp_tolerance is node_merge_tolerance).
  ChainOptions chain;
  /// With the complexity mechanism on, a measurement flagged more degenerate than
  /// chain.max_degeneracy gets up to this sigma along its degenerate direction
  /// (degeneracy_inflation.h) [m]. 0 (the default): off. The front-ends' covariances already
  /// widen their degenerate directions (the LiDAR's from its Hessian, 0.1-0.15 m along the
  /// corridor where it errs by 0.1 m); adding 1 m on top cost accuracy on every recording of
  /// bench_fusion --seeds 3 (2026-12-20: mean ATE indoor / corridor / outdoor 0.041 / 0.089 /
  /// 0.096 m with 1 m, 0.042 / 0.087 / 0.086 with 0.3 m, 0.039 / 0.073 / 0.079 with 0), the
  /// leak of an imprecise direction into the well-observed axes included.
  double degenerate_sigma = 0.0;
  /// Solves between two marginal-covariance updates (>= 1).
  int covariance_every = 5;
  std::string validate() const;  ///< empty when valid
  /// The chain options the estimator uses: `chain` with its stamp_tolerance set to
  /// node_merge_tolerance.
  ChainOptions effectiveChain() const;
};

/// Per-measurement cost of the estimator (the latency benchmark's figures).
struct SolveRecord {
  double t = 0.0;            ///< measurement t_end [s]
  std::string sensor_id;
  double compute_ms = 0.0;   ///< wall time of assessment + solve + marginalisation + covariance
  double solve_ms = 0.0;     ///< of which the Ceres solve
  double marginalise_ms = 0.0;
  double covariance_ms = 0.0;
  double wait_s = 0.0;       ///< input time the measurement waited for the IMU [s]
  int iterations = 0;
  int nodes = 0;
  bool accepted = false;
};

class SlidingWindowEstimator : public Estimator {
 public:
  explicit SlidingWindowEstimator(const SlidingWindowOptions& options);
  ~SlidingWindowEstimator() override;

  void setInitialState(const NavState& state) override;
  bool addImu(const ImuSample& sample, std::string* why) override;
  bool addMeasurement(const SensorMeasurement& m, std::string* why) override;
  bool hasState() const override;
  NavState state() const override;
  Mat6 poseCovariance() const override;
  FusionStatus status() const override;
  std::string name() const override;

  /// New adaptive parameters (dynamic_reconfigure); histories and the window are kept.
  void setAdaptiveOptions(const AdaptiveFusionOptions& options);
  const SlidingWindowOptions& options() const;
  /// Nodes in the window, and the per-measurement records (the latest 100000 to 200000).
  int windowSize() const;
  const std::vector<SolveRecord>& solveRecords() const;
  /// Records appended since construction (the newest solveCount() - previous count of
  /// solveRecords() are new; older ones may have been dropped).
  long solveCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
