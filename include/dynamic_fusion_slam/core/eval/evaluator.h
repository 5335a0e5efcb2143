/**
 * @file evaluator.h
 * @brief The whole trajectory evaluation in one call: association, alignment, ATE, RPE,
 * tracking rate, recovery after faults and the indices ICI, ATI, FTS (see indices.h).
 *
 * Frames: the ground truth and the estimate are T_world_body in their own world frames; the
 * alignment maps the estimate's world into the ground truth's. Stamps in seconds; the estimate
 * is shifted by `association.time_offset` into the ground-truth clock, fault windows are in
 * the ground-truth clock. The recovery envelope of each fault leaves out the frames inside the
 * other faults, each widened by the drift window (drift_window_frames * frame_period), and
 * those of an earlier fault until it recovered (all later frames when it did not).
 *
 * Given the local drift of a control run (the same estimator on the same recording without its
 * faults), each fault's recovery is also counted against it (recoveryFramesAgainst()), with the
 * same frames left out, an earlier fault's until it recovered by that count.
 */
#pragma once

#include "dynamic_fusion_slam/core/eval/alignment.h"
#include "dynamic_fusion_slam/core/eval/association.h"
#include "dynamic_fusion_slam/core/eval/ate.h"
#include "dynamic_fusion_slam/core/eval/covariance_io.h"
#include "dynamic_fusion_slam/core/eval/indices.h"
#include "dynamic_fusion_slam/core/eval/recovery.h"
#include "dynamic_fusion_slam/core/eval/rpe.h"
#include "dynamic_fusion_slam/core/eval/tracking_rate.h"
#include "dynamic_fusion_slam/core/types.h"

#include <cstddef>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// Options of evaluate().
struct EvaluationOptions {
  AssociationOptions association;          ///< max_dt and time_offset also drive the tracking rate
  AlignmentMode alignment = AlignmentMode::SE3;
  RpeOptions rpe;
  double gap_threshold = 0.2;              ///< tracking-rate gap counted as lost [s]
  double span_begin = -1e300;              ///< tracking-rate span clip [s] (gt clock)
  double span_end = 1e300;
  RecoveryOptions recovery;
  int drift_window_frames = 10;            ///< window of the local drift series (recovery input)
  int fts_horizon_frames = kFtsHorizonFrames;
  IciOptions ici;

  /// Empty when usable, otherwise what is wrong (first problem found).
  std::string validate() const;
};

/// A per-frame error series and its stamps, e.g. the local drift of rpe.h.
struct DriftSeries {
  std::vector<double> stamps;
  std::vector<double> values;
};

/// Per-fault figures.
struct FaultReport {
  FaultWindow window;
  RecoveryResult recovery;          ///< on the local drift series, against the pre-fault envelope
  bool has_control = false;         ///< a control run's drift was given
  RecoveryResult recovery_vs_control;  ///< against the control run's drift (has_control)
  TrackingResult tracking_within;   ///< over [t0, t1 + horizon frames]
};

/// Everything evaluate() measured.
struct EvaluationReport {
  bool ok = false;
  std::string error;                  ///< why the evaluation failed (ok == false)
  std::vector<std::string> warnings;  ///< parts that could not be computed, with reasons
  std::size_t gt_poses = 0;
  std::size_t est_poses = 0;
  std::size_t matched = 0;
  std::size_t unmatched = 0;
  AlignmentMode alignment_mode = AlignmentMode::SE3;
  Alignment alignment;
  AteResult ate;
  RpeResult rpe;                      ///< rpe.ok false: see warnings
  TrackingResult tracking;
  double path_length = 0.0;           ///< ground-truth path length over the tracking span [m]
  double frame_period = 0.0;          ///< median interval of the matched estimates [s]
  std::vector<FaultReport> faults;
  /// With faults: the per-frame error the recoveries use (local drift, rpe.h) at the matched
  /// estimates' stamps; a control run's is what evaluate() takes as `control`.
  DriftSeries drift;
  bool has_ici = false;
  IciResult ici;
  double ati = 0.0;                   ///< NaN when undefined
  double fts = 0.0;                   ///< NaN when there are no faults
};

/**
 * Evaluate `est` against `gt`. `covariances` may be null (no ICI); `control` may be null (no
 * recovery against a control run), otherwise a control run's `drift`, matched to this run's
 * frames by the nearest stamp within half a frame period. Fails (ok false) on invalid options,
 * empty/unsorted input, no overlap, or a failed alignment/ATE; RPE, recovery and ICI problems
 * become warnings.
 */
EvaluationReport evaluate(const Trajectory& gt, const Trajectory& est,
                          const std::vector<FaultWindow>& faults,
                          const std::vector<StampedCovariance>* covariances,
                          const EvaluationOptions& options = EvaluationOptions(),
                          const DriftSeries* control = nullptr);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
