/**
 * @file association.h
 * @brief Time association of an estimated trajectory to the ground truth.
 *
 * Each estimate stamp, shifted by `time_offset` into the ground-truth clock
 * (t_gt = t_est + time_offset), is paired with the nearest ground-truth pose when the stamps
 * differ by at most `max_dt`. With `interpolate`, the ground truth is instead interpolated at
 * the estimate stamp (linear in position, slerp in rotation) when the estimate lies between
 * two ground-truth poses at most `max_interpolation_gap` apart; otherwise the nearest rule
 * applies. A ground-truth pose may serve several estimates. Estimates that find no partner
 * are counted, not fatal.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <cstddef>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// Options of associate().
struct AssociationOptions {
  double max_dt = 0.02;                  ///< largest |t_gt - t_est'| of a pair [s]
  bool interpolate = false;              ///< interpolate the ground truth at the estimate stamp
  double max_interpolation_gap = 0.1;    ///< largest ground-truth interval to interpolate over [s]
  double time_offset = 0.0;              ///< added to estimate stamps [s]

  /// Empty when usable, otherwise what is wrong.
  std::string validate() const;
};

/// Matched pairs: gt[k] and est[k] belong together (same length).
struct Association {
  bool ok = false;
  std::string error;
  Trajectory gt;                        ///< ground truth at the pairs (interpolated or nearest)
  Trajectory est;                       ///< estimates of the pairs, stamps shifted by time_offset
  std::vector<std::size_t> est_index;   ///< index of est[k] in the input estimate
  std::vector<std::size_t> gt_index;    ///< nearest (or lower bracketing) ground-truth index
  std::size_t unmatched = 0;            ///< estimates without a partner
  std::size_t interpolated = 0;         ///< pairs whose ground truth was interpolated
};

/**
 * Associate `est` to `gt` (both in increasing stamp order). Errors: empty input, unsorted
 * stamps, invalid options, or no pair at all ("no overlap"), with the two time ranges.
 */
Association associate(const Trajectory& gt, const Trajectory& est,
                      const AssociationOptions& options = AssociationOptions());

/// Index of the stamp in increasing `stamps` nearest to `t` (stamps non-empty).
std::size_t nearestIndex(const std::vector<double>& stamps, double t);

/// Pose between a (at ta) and b (at tb) at time t: linear position, slerp rotation.
Pose3 interpolatePose(const StampedPose& a, const StampedPose& b, double t);

/// True when stamps are strictly increasing (an empty or single-pose trajectory is sorted).
bool isStrictlyIncreasing(const Trajectory& trajectory);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
