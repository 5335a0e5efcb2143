/**
 * @file rpe.h
 * @brief Relative pose error (RPE), KITTI-style per travelled distance, and a per-frame local
 * drift series (used for the recovery time).
 *
 * Pairs (i, j) of matched poses: in Distance mode j is the first frame whose ground-truth
 * path length from i reaches the segment length L (KITTI odometry devkit); in Frames mode
 * j = i + delta and L is the ground-truth path length between them. The relative error is
 * E = (G_i^-1 G_j)^-1 (P_i^-1 P_j) (G ground truth, P estimate, both T_world_body). Per pair:
 * translational error ||t(E)|| [m] and 100 ||t(E)|| / L [%], rotational error angle(E) [deg]
 * and angle(E) / L [deg/m]. The estimate should already carry the alignment scale (RPE is
 * invariant to a rigid alignment, not to a scale).
 */
#pragma once

#include "dynamic_fusion_slam/core/eval/ate.h"
#include "dynamic_fusion_slam/core/types.h"

#include <cstddef>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// How RPE pairs are formed.
enum class RpeMode { Distance, Frames };

/// Options of computeRpe().
struct RpeOptions {
  RpeMode mode = RpeMode::Distance;
  std::vector<double> segment_lengths{1.0, 2.0, 5.0};  ///< Distance mode: L [m], each > 0
  int delta_frames = 10;      ///< Frames mode: j = i + delta_frames (>= 1)
  int step_frames = 1;        ///< stride of the start frame i (>= 1; KITTI uses 10)
  /// Frames mode: pairs with a ground-truth path shorter than this [m] give m and deg but no
  /// % or deg/m.
  double min_path_length = 1e-3;

  /// Empty when usable, otherwise what is wrong.
  std::string validate() const;
};

/// RPE of one segment length (Distance mode) or of the frame delta (Frames mode).
struct RpeSegment {
  double length = 0.0;          ///< L [m] (Distance) or mean path length of the pairs (Frames)
  std::size_t pairs = 0;
  ErrorStats translation_m;     ///< ||t(E)|| [m]
  ErrorStats translation_pct;   ///< 100 ||t(E)|| / L [%]
  ErrorStats rotation_deg;      ///< angle(E) [deg]
  ErrorStats rotation_deg_per_m;///< angle(E) / L [deg/m]
};

/// RPE result: one entry per segment length that produced at least one pair.
struct RpeResult {
  bool ok = false;
  std::string error;
  std::vector<RpeSegment> segments;
  double mean_translation_pct = 0.0;    ///< mean over all pairs of all segments [%]
  double mean_rotation_deg_per_m = 0.0; ///< mean over all pairs of all segments [deg/m]
  std::vector<double> skipped_lengths;  ///< Distance mode: lengths longer than the path
};

/// Cumulative ground-truth path length at each pose [m] (first entry 0).
std::vector<double> pathLengths(const Trajectory& trajectory);

/// The relative error E = (G_i^-1 G_j)^-1 (P_i^-1 P_j).
Pose3 relativeError(const Pose3& gi, const Pose3& gj, const Pose3& pi, const Pose3& pj);

/**
 * RPE of matched trajectories (gt[k] pairs with est[k]). Errors: length mismatch, fewer than
 * 2 pairs, invalid options, no pair for any segment length (path shorter than every L).
 */
RpeResult computeRpe(const Trajectory& gt, const Trajectory& est,
                     const RpeOptions& options = RpeOptions());

/**
 * Local drift per frame: e_k = ||t(E(k - window, k))|| [m], the translational error of the
 * motion over the last `window` frames; NaN for k < window. Empty on a length mismatch or
 * window < 1.
 */
std::vector<double> localDriftSeries(const Trajectory& gt, const Trajectory& est, int window);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
