/**
 * @file tracking_rate.h
 * @brief Tracking rate: the share of the ground-truth time span covered by valid estimates.
 *
 * An estimate is valid when a ground-truth stamp lies within `max_dt` of it (after the time
 * offset) and it is not flagged lost. Over the evaluated span [b, e] (the ground-truth span,
 * optionally clipped by `t_begin`/`t_end`) the valid stamps v_1 < ... < v_m inside it split
 * the span into gaps b..v_1, v_1..v_2, ..., v_m..e; every gap longer than `gap_threshold`
 * counts entirely as lost time. rate = 1 - lost / (e - b) in [0, 1]; no valid stamp in the
 * span gives 0.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <cstddef>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// Options of trackingRate().
struct TrackingOptions {
  double max_dt = 0.02;          ///< estimate-to-ground-truth stamp tolerance [s]
  double time_offset = 0.0;      ///< added to estimate stamps [s]
  double gap_threshold = 0.2;    ///< gaps longer than this are lost time [s]
  double t_begin = -1e300;       ///< evaluated span starts at max(gt start, t_begin) [s]
  double t_end = 1e300;          ///< evaluated span ends at min(gt end, t_end) [s]

  /// Empty when usable, otherwise what is wrong.
  std::string validate() const;
};

/// Result of trackingRate().
struct TrackingResult {
  bool ok = false;
  std::string error;
  double rate = 0.0;             ///< covered share of the span, [0, 1]
  double span = 0.0;             ///< e - b [s]
  double lost_time = 0.0;        ///< sum of the gaps longer than the threshold [s]
  std::size_t lost_gaps = 0;     ///< number of such gaps
  std::size_t valid_estimates = 0;  ///< valid estimate stamps inside the span
  double span_begin = 0.0;       ///< b [s]
  double span_end = 0.0;         ///< e [s]
};

/**
 * Tracking rate. `gt_stamps` and `est_stamps` increasing; `lost` empty or one flag per
 * estimate (true = the estimator reported itself lost). Errors: empty/unsorted ground truth,
 * lost of the wrong size, invalid options, an empty span (e <= b).
 */
TrackingResult trackingRate(const std::vector<double>& gt_stamps,
                            const std::vector<double>& est_stamps, const std::vector<bool>& lost,
                            const TrackingOptions& options = TrackingOptions());

/// Stamps of a trajectory.
std::vector<double> stampsOf(const Trajectory& trajectory);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
