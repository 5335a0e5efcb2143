/**
 * @file measurement_chain.h
 * @brief Chaining of map- and keyframe-based front-ends' increments into long measurements.
 *
 * A LiDAR front-end registering scans to its local map, or a visual front-end tracking a
 * keyframe, reports increments T_prev^-1 T_cur of its own poses. Those poses are nearly drift
 * free against the front-end's map, so the errors of consecutive increments cancel: a step
 * error of 4 degrees during an IMU noise burst is undone by the next registrations. Fused one
 * by one, the increments would random-walk; fused as one chain from an anchor (a past node,
 * its fused pose held), the graph keeps the front-end's freedom from drift and a heading error
 * the fusion picked up during a fault is pulled back out.
 *
 * Rules (per sensor):
 *  - a step continues the chain when it starts where the last one ended, the anchor's pose is
 *    still known, the chain is younger than `span`, and the step is trustworthy as part of the
 *    front-end's frame: not longer than `max_step` (a longer one bridged a gap on the
 *    front-end's own guess). Otherwise a new chain starts at the step's start.
 *  - a step flagged more degenerate than `max_degeneracy` (with a degenerate direction), from
 *    the `degenerate_min_run`-th step in a row flagged along a steady direction on, stays in
 *    the chain (or starts one), but the front-end's frame may slip along that direction (in a corridor the
 *    local map slides with the scans along the axis, while the walls still fix the heading and
 *    the lateral position): the step's variance along the direction is accumulated over the
 *    chain's links (in the anchor frame) and added to the chained covariance, so the chain
 *    keeps its drift-free lateral and heading information and none along the axis.
 *  - a chain that slipped (above) knows little along the slip's direction, while the steps
 *    after the degeneracy are precise there again (outdoors, after a run of flagged steps the
 *    LiDAR chain carried 1.4 m of slip for 15 s, and with the camera gone the estimate
 *    drifted 0.4 m in 3 s against registrations good to 1 cm). So the first unflagged step
 *    restarts the chain when the slip's largest standard deviation exceeds
 *    `slip_restart_ratio` times the step's own along that direction.
 *  - the estimator drops a chain whose own innovation (chained pose against the current
 *    estimate) is more than `consistency_gate` standard deviations off: the front-end's frame
 *    moved (after a LiDAR dropout, before the front-end bridged gaps (max_bridged_gap in
 *    lidar_odometry.h), the first registrations against the old map slipped 0.2 m each with
 *    a 2 cm sigma, so a chain through them was 0.6 m off). restartWith() then
 *    fuses the step alone and starts the chain from it. (This check belongs to the innovation
 *    gate: static fusion, without the gate, takes every chain as it is.) The check leaves out
 *    the innovation's roll and pitch (untiltedMahalanobisSquared): a front-end's frame slips in
 *    position and heading, which nothing else fixes, while a tilt disagreement means that the
 *    estimate's tilt moved, e.g. 0.7 deg for a moment when the corridor's wheels came back
 *    from a dropout; the chain is what brings it back (a chain restarted there held the error
 *    for the rest of the run, and the height drifted 11 mm/s against 5).
 *  - a refused step (gate) is still composed: the front-end's frame survives bad
 *    registrations (during an IMU noise burst the LiDAR steps were off by up to 4 degrees, the
 *    chain through them by 1 cm). When the refused step was the chain's only link, or when the
 *    step was not trustworthy, the chain restarts at the step's end.
 *  - the chained covariance is twice the step's (the errors of both ends) plus the front-end's
 *    slow drift, isotropic and proportional to the path length of the chain. With `frames`,
 *    the step's alone (the error of its end): the error at the anchor (the first link's
 *    covariance, anchorCovariance()) is the chain frame's, once per chain (ChainFrame in
 *    sliding_window_graph.h).
 *  - a LiDAR front-end's drift follows how well its registrations fix the pose: each sweep is
 *    inserted into the local map at its registered pose, so a part of each step's error stays
 *    in the map and carries on. Its rate [m per m] is lidar_drift_translation plus
 *    lidar_drift_per_sigma times the mean over the chain's links of the step's position
 *    standard deviation (the square root of the middle eigenvalue of its 3x3 covariance: the
 *    largest is a degenerate direction's, accounted for by the slip). The rotation's likewise.
 *    Indoors (1 cm registrations) the long chains drifted 0.0014 m/m, outdoors (2-3 cm)
 *    0.003-0.004 m/m: the fixed rate before (0.003 m/m) was ten times too pessimistic in the
 *    hall, and the other sensors pulled the estimate off the LiDAR there.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <functional>
#include <map>
#include <string>

namespace dynamic_fusion_slam {
namespace core {

struct ChainOptions {
  double span = 30.0;                     ///< longest chain [s]; 0 disables chaining
  double max_step = 0.5;                  ///< longer steps are not chained [s]
  double max_degeneracy = 0.5;            ///< more degenerate steps are not chained [0, 1]
  double consistency_gate = 6.0;          ///< [standard deviations] of a chain's innovation
  /// Degenerate steps stay in the chain with their variance along the degenerate direction
  /// accumulated (false: they restart it, the rule before 2026-12-14; for comparisons).
  bool chain_degenerate = true;
  /// Each chain is fused against a frame of its own (ChainFrame, sliding_window_graph.h): its
  /// measurements then carry their own error only and the anchor's error is counted once.
  /// Off (the default): each carries both, twice the step's covariance, fused from the anchor
  /// node, or from its pose held fixed once it left the window. See ChainFrame for the figures.
  bool frames = false;
  /// With frames: the frame-to-anchor factor's covariance is the first link's times this
  /// (> 0; below 1 ties the frame to the anchor node, see ChainFrame for what it changes).
  double frame_anchor_scale = 1.0;
  /// Flagged steps in a row (directions within degenerate_direction_tolerance) from which on
  /// they are chained; the ones before are fused alone (>= 1: the first flagged step after a
  /// well-constrained one, e.g. the first registration after a dropout, never is).
  int degenerate_min_run = 2;
  double degenerate_direction_tolerance = 0.5;  ///< [rad] between consecutive flagged steps
  /// An unflagged step restarts a chain whose slip's largest standard deviation is more than
  /// this many times the step's own along that direction (0: never).
  double slip_restart_ratio = 3.0;
  double stamp_tolerance = 2e-3;          ///< a step continues when it starts this close [s]
  /// LiDAR chain drift rate: a fixed part [m per m travelled] plus lidar_drift_per_sigma [1/m]
  /// times the mean standard deviation of the chain's steps (the file comment's last rule; the
  /// same for the rotation, with the steps' rotation standard deviation). Most of a long
  /// chain's error is common to every chain from its anchor (it does not grow with the chain's
  /// age: 2-5 mrad of rotation in every age bucket), which no per-factor covariance can
  /// express: stating all of it (0.15 and 0.03, NEES/dof 0.4-0.6 at 10-30 s, session 18) made
  /// each factor weak and let the IMU and the wheels bend the trajectory's shape. 0.06 and 0.012
  /// keep part of it (NEES/dof 0.8-6 at 10-30 s; the estimate's own covariance as consistent as
  /// before): ATE indoors and outdoors 5-15% lower (README, session 19). Until session 18 a
  /// fixed 0.003 m/m and 2e-4 rad/m.
  double lidar_drift_translation = 0.0;
  double lidar_drift_rotation = 0.0;      ///< [rad per m travelled]
  double lidar_drift_per_sigma = 0.06;    ///< [1/m] times the steps' position sigma [m]
  double lidar_drift_rotation_per_sigma = 0.012;  ///< [1/m] times their rotation sigma [rad]
  double visual_drift_translation = 0.01; ///< stereo / RGB-D chain drift [m per m]
  double visual_drift_rotation = 5e-4;    ///< [rad per m]
  std::string validate() const;           ///< empty when valid
};

/**
 * Mahalanobis distance squared of a chain's innovation @p nu (translation, rotation in the
 * body frame at its end, as relativePoseError()) with covariance @p cov, over position and
 * heading only: the rotation is taken to the world frame with @p R_world_body and its world x
 * and y components (roll, pitch) are left out (4 dof). NaN as mahalanobisSquared() does (a
 * non-finite innovation, a covariance that is not positive definite): never consistent.
 */
double untiltedMahalanobisSquared(const Vec6& nu, const Mat6& cov, const Mat3& R_world_body);

class MeasurementChains {
 public:
  explicit MeasurementChains(const ChainOptions& options = ChainOptions());

  /// Whether @p m is chained at all (relative LiDAR / stereo / RGB-D, span > 0).
  bool chains(const SensorMeasurement& m) const;

  /**
   * Extends @p m's sensor chain with @p m (see the rules above) and returns the chained
   * measurement (t_start = the anchor; equal to @p m for a chain's first link).
   * @p pose_known tells whether the graph still knows the pose at a stamp (the anchor).
   */
  SensorMeasurement extend(const SensorMeasurement& m,
                           const std::function<bool(double)>& pose_known);

  /// Whether a chain whose innovation has Mahalanobis distance squared @p d2 (6 dof) is kept.
  bool consistent(double d2) const;

  /// Drops @p m's sensor chain and starts a new one with @p m (the step just extended).
  void restartWith(const SensorMeasurement& m);

  /// After the estimator judged the step that ended at @p t_end: refused or fused.
  void close(const std::string& sensor_id, double t_end, bool refused);

  /// Forgets a sensor's chain (its front-end failed).
  void reset(const std::string& sensor_id);

  /// Anchor stamp of a sensor's chain (NaN when it has none); for the status and tests.
  double anchor(const std::string& sensor_id) const;

  /// Links of a sensor's chain (0 when it has none).
  int links(const std::string& sensor_id) const;

  /// The covariance of the front-end's error at its chain's anchor: the first link's (zero
  /// when it has no chain).
  Mat6 anchorCovariance(const std::string& sensor_id) const;

 private:
  struct Chain {
    double anchor = 0.0;
    double last = 0.0;
    Pose3 pose = Pose3::Identity();
    int links = 0;
    double path = 0.0;  ///< [m]
    Mat3 slip = Mat3::Zero();  ///< variance accumulated along degenerate directions (anchor frame)
    bool trusted = true;  ///< the last step may be part of a chain
    Mat6 anchor_cov = Mat6::Zero();  ///< the first link's covariance
    double sigma_sum_t = 0.0;  ///< sum over the (LiDAR) links of the step's position sigma [m]
    double sigma_sum_r = 0.0;  ///< of its rotation sigma [rad]
  };
  void restart(Chain* c, double t) const;
  /// Whether @p c's slip is more than slip_restart_ratio times @p m's own standard deviation
  /// along the slip's main direction.
  bool slipExceedsStep(const Chain& c, const SensorMeasurement& m) const;

  /// Consecutive flagged steps of a sensor along a steady direction (kept over restarts).
  struct DegenerateRun {
    int steps = 0;
    Vec3 direction = Vec3::Zero();  ///< of the last flagged step (body frame)
  };

  ChainOptions options_;
  std::map<std::string, Chain> chains_;
  std::map<std::string, DegenerateRun> runs_;
  /// Each sensor's run before its last extend(): restartWith() repeats that step from it.
  std::map<std::string, DegenerateRun> runs_before_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
