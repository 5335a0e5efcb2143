/**
 * @file sensor_health.h
 * @brief Per-sensor health indicator and state machine (the paper's Eq. 8).
 *
 *     h = l1 * std_z + l2 * rate + l3 * dropouts
 *
 * over the last T = window measurements of the sensor, with
 *
 * - z_k = sqrt(d_k^2 / dof_k), the RMS whitened innovation per component of measurement k
 *   (d^2 = nu^T Sigma^-1 nu); z ~ 1 for a consistent sensor whatever the dimension.
 * - std_z = sqrt(mean_T (z_k - 1)^2): the spread of z about its nominal value 1 (rather than
 *   about the sample mean, so a constant bias counts as well as a spread; ~0.3 for a
 *   consistent 6-DoF sensor, ~2 for one whose errors are 3x its covariance).
 * - rate = mean over consecutive pairs in the window of |z_k - z_k-1| (per measurement, not
 *   per second, so it does not depend on the sensor rate; ~0.33 for a consistent sensor).
 * - dropouts = sum over the window of the inputs the front-end reported dropped
 *   (quality.dropout_count) plus one per measurement that was invalid (front-end failure) or
 *   gated; such measurements carry no z. The dropouts reported by the first measurement after
 *   a timeout are not counted (the timeout has already failed the sensor for that gap).
 *
 * A consistent sensor has h ~ 0.6 with the defaults (thresholds 2 and 5).
 *
 * State machine (thresholds degraded_threshold <= failed_threshold):
 * - Healthy  -> Degraded   when h > degraded_threshold; -> Failed when h > failed_threshold.
 * - Degraded -> Healthy    when h <= degraded_threshold; -> Failed when h > failed_threshold.
 * - Failed   -> Recovering on a usable measurement (with a z) with h <= failed_threshold,
 *   where h is first re-evaluated without the failure: the window forgets every entry up to the
 *   last one without a z and the dropouts the first entry after it reported. Otherwise the
 *   invalid measurements of the failure itself would hold the sensor Failed (and unfused) for up
 *   to T measurements after it works again (a 3 s camera blur kept the stereo out for 1 s). A
 *   sensor failed by its innovations (every entry has a z) keeps its window.
 * - Recovering -> Healthy  after recovery_frames consecutive usable measurements with
 *   h <= degraded_threshold (a measurement above it restarts the count); -> Failed when
 *   h > failed_threshold or on an invalid measurement (the front-end failed again: a sensor
 *   that flickers between valid and invalid does not stay Recovering).
 * - any -> Failed          when no measurement arrived for more than sensor_timeout seconds
 *   (checked by tick(now) and at each update). On a timeout the window is cleared: the
 *   history before the gap says nothing about the sensor after it.
 * A sensor never seen is Failed once sensor_timeout has passed since the first tick().
 * Disabled: the state stays Healthy (h and its terms are still computed).
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"
#include "dynamic_fusion_slam/core/fusion/estimator.h"

#include <deque>
#include <string>

namespace dynamic_fusion_slam {
namespace core {

/// Options of SensorHealth (the health tab of cfg/Fusion.cfg).
struct HealthOptions {
  bool enabled = true;
  double lambda_1 = 1.0;
  double lambda_2 = 1.0;
  double lambda_3 = 0.5;
  int window = 20;                  ///< T [measurements]
  double degraded_threshold = 2.0;
  double failed_threshold = 5.0;
  double sensor_timeout = 0.5;      ///< [s]
  int recovery_frames = 5;

  static HealthOptions from(const AdaptiveFusionOptions& o);
  std::string validate() const;  ///< empty when valid
};

/// One measurement as the health monitor sees it.
struct HealthObservation {
  double t = 0.0;                ///< measurement stamp [s]
  double mahalanobis_sq = -1.0;  ///< d^2 (negative / NaN: none; the measurement counts as a dropout)
  int dof = 6;
  bool invalid = false;          ///< front-end failure
  bool gated = false;            ///< rejected by the innovation gate
  int dropout_count = 0;         ///< quality.dropout_count
};

/// The indicator and its weighted terms (std_term + rate_term + dropout_term = h).
struct HealthReport {
  SensorState state = SensorState::Healthy;
  double h = 0.0;
  double std_term = 0.0;      ///< l1 * std_z
  double rate_term = 0.0;     ///< l2 * rate
  double dropout_term = 0.0;  ///< l3 * dropouts
  int dropouts = 0;           ///< dropouts in the window
  int consecutive_good = 0;   ///< counter while Recovering
  bool changed = false;       ///< the state changed in this call
};

class SensorHealth {
 public:
  explicit SensorHealth(const HealthOptions& options = HealthOptions());

  /// One measurement. A stamp that is not finite or older than the last one is ignored
  /// (returns false, report unchanged).
  bool update(const HealthObservation& obs);
  /// Checks the timeout at time @p now [s] (e.g. at every IMU sample or fusion step).
  void tick(double now);

  const HealthReport& report() const { return report_; }
  SensorState state() const { return report_.state; }
  double lastStamp() const { return last_stamp_; }
  void reset();
  const HealthOptions& options() const { return options_; }
  /// New options; the window is kept and re-evaluated at the next update.
  void setOptions(const HealthOptions& o) { options_ = o; }

 private:
  struct Entry {
    double z = -1.0;  ///< negative: no z
    int dropouts = 0;
  };
  void recompute();
  /// Drops the failure's entries from the window (see the state machine in the file comment).
  void forgetFailureEpisode();
  void setState(SensorState s);

  HealthOptions options_;
  std::deque<Entry> window_;
  HealthReport report_;
  double last_stamp_ = -1.0;
  bool seen_ = false;
  double first_tick_ = 0.0;
  bool ticked_ = false;
  bool ignore_next_dropouts_ = false;
  bool timed_out_ = false;  ///< the current gap has already been handled
};

}  // namespace core
}  // namespace dynamic_fusion_slam
