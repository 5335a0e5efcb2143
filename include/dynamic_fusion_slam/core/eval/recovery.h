/**
 * @file recovery.h
 * @brief Recovery time after a fault, in frames, from a per-frame error series.
 *
 * Given a fault window [t0, t1] and a per-frame error e_k at stamps t_k (the project uses the
 * local drift of rpe.h, a relative error that returns to normal once the estimator recovers;
 * an absolute error would keep the drift accumulated during the fault):
 *  - pre-fault envelope: over the last `pre_window_frames` finite errors with t_k < t0 that
 *    are not inside one of the `excluded` windows (the other faults, so that the reference is
 *    the estimator's fault-free behaviour and not the tail of an earlier fault),
 *    envelope = mean + max(k_sigma * std, min_margin) (population std);
 *  - the first post-fault frame p is the first with t_k > t1;
 *  - recovery = q - p for the first q >= p such that e_q .. e_{q+hold_frames-1} are all finite
 *    and <= envelope (hold_frames frames in total, q included);
 *  - -1 when no such q exists (including a series that ends before the hold is complete).
 * Fewer than `min_pre_frames` pre-fault errors make the envelope undefined: an error result.
 *
 * Why 200 reference frames (10 s at 20 Hz) and the exclusion (2026-12-20, bench_fusion on
 * indoor_hall_faults): the local drift of a healthy estimator changes with the place along the
 * trajectory (6.2 +- 2.1 mm over 5-7.5 s, 10.8 +- 5.5 mm over 12.5-15 s, in a run without any
 * fault there). With 50 frames the camera darkness at 8-12 s "took 94 frames" to recover, and
 * so did the same window in a control run with the darkness removed from the schedule: the
 * 2.5 s before it were the quietest of the run, not the estimator's normal. The 50 frames
 * before later faults also overlapped the previous fault (the crowd's reference ended in the
 * IMU bias jump, the time offset's inside the occlusion), loosening their envelopes.
 */
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// A fault window [t0, t1] [s], ground-truth clock.
struct FaultWindow {
  double t0 = 0.0;
  double t1 = 0.0;
};

/// Options of recoveryFrames().
struct RecoveryOptions {
  int pre_window_frames = 200;  ///< frames before t0 forming the envelope (>= 1)
  int min_pre_frames = 5;       ///< fewer finite pre-fault errors: envelope undefined (>= 2)
  double k_sigma = 3.0;         ///< envelope = mean + k_sigma * std (>= 0)
  /// Lower bound of the margin above the mean (units of e; 1 mm of local drift by default, so
  /// that a numerically perfect pre-fault series does not make every later frame "outside").
  double min_margin = 1e-3;
  int hold_frames = 10;         ///< frames the error must stay inside (>= 1)

  /// Empty when usable, otherwise what is wrong.
  std::string validate() const;
};

/// Result for one fault window.
struct RecoveryResult {
  bool ok = false;
  std::string error;
  int recovery_frames = -1;     ///< frames after t1 until back inside (-1: never)
  double envelope = 0.0;        ///< mean + margin of the pre-fault error
  double margin = 0.0;          ///< max(k_sigma * std, min_margin) of the pre-fault error
  double pre_mean = 0.0;
  double pre_std = 0.0;
  std::size_t pre_frames = 0;   ///< finite pre-fault errors used
  std::size_t excluded_frames = 0;  ///< pre-fault errors skipped inside `excluded` windows
  std::size_t post_frames = 0;  ///< frames after t1 in the series
};

/**
 * Recovery frames for `fault`. `stamps` increasing, one per error (errors may be NaN: ignored
 * before the fault, "outside" after it). Pre-fault errors with t0 <= t_k <= t1 of a window in
 * `excluded` are left out of the envelope (the caller widens the windows by what a frame's
 * error looks back over, e.g. the local drift window). Errors: size mismatch, unsorted
 * stamps, invalid window (t1 < t0 or non-finite), invalid options, too few pre-fault frames.
 */
RecoveryResult recoveryFrames(const std::vector<double>& stamps, const std::vector<double>& errors,
                              const FaultWindow& fault,
                              const RecoveryOptions& options = RecoveryOptions(),
                              const std::vector<FaultWindow>& excluded = {});

/**
 * Recovery against a control: the same as recoveryFrames() except that frame k is inside when
 * e_k <= reference_k + margin, where reference_k is the error of a control run without the
 * fault at the same frame (aligned with `stamps`, e.g. by resampleNearest(); NaN: outside) and
 * the margin is the one of the envelope (max(k_sigma * std, min_margin) of the pre-fault
 * errors). The pre-fault envelope measures "normal" by the estimator's errors before the fault,
 * but the local drift changes along a trajectory by more than its spread: on indoor_hall_faults
 * a control run with the camera darkness at 8-12 s weakened to nothing still "took" 49 frames
 * to get back inside. Against the control the place's own drift is the reference.
 */
RecoveryResult recoveryFramesAgainst(const std::vector<double>& stamps,
                                     const std::vector<double>& errors,
                                     const std::vector<double>& reference, const FaultWindow& fault,
                                     const RecoveryOptions& options = RecoveryOptions(),
                                     const std::vector<FaultWindow>& excluded = {});

/// The values of (from_stamps, from_values) at the nearest stamp to each of `stamps` within
/// `tolerance` [s] (NaN where there is none; nearestIndex() of association.h, so a tie goes to
/// the earlier stamp). from_stamps increasing.
std::vector<double> resampleNearest(const std::vector<double>& from_stamps,
                                    const std::vector<double>& from_values,
                                    const std::vector<double>& stamps, double tolerance);

/**
 * Parse "t0:t1,t0:t1" into windows; false (with `error`) on a malformed entry or t1 < t0.
 */
bool parseFaultWindows(const std::string& text, std::vector<FaultWindow>* windows,
                       std::string* error);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
