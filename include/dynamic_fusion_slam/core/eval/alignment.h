/**
 * @file alignment.h
 * @brief Alignment of an estimated trajectory to the ground truth before ATE.
 *
 * The alignment is a similarity x_gt = s * R * x_est + t mapping the estimate's world frame
 * into the ground-truth world frame. SE(3) and Sim(3) use the closed form of
 * S. Umeyama, "Least-squares estimation of transformation parameters between two point
 * patterns", IEEE TPAMI 13(4), 1991: with the means mu_x, mu_y, the variance sigma_x^2 of the
 * source points and the cross-covariance Sigma_xy = 1/n sum (y_i - mu_y)(x_i - mu_x)^T =
 * U D V^T, R = U S V^T where S = diag(1, 1, -1) when det(U) det(V) < 0 (the reflection fix)
 * and I otherwise, s = tr(D S) / sigma_x^2 (Sim(3); 1 for SE(3)), t = mu_y - s R mu_x.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// How the estimate is aligned to the ground truth.
enum class AlignmentMode {
  None,       ///< identity: both trajectories already share a world frame
  FirstPose,  ///< T = T_gt(0) * T_est(0)^-1: the first matched poses coincide
  SE3,        ///< least-squares rotation + translation of the positions (Umeyama)
  Sim3        ///< as SE3 plus a scale (monocular-style estimates)
};

/// Name of a mode ("none", "first", "se3", "sim3").
const char* alignmentModeName(AlignmentMode mode);

/// Parse a mode name (as alignmentModeName); false when unknown.
bool parseAlignmentMode(const std::string& name, AlignmentMode* mode);

/// A similarity transform x_gt = scale * rotation * x_est + translation.
struct Alignment {
  bool ok = false;
  std::string error;
  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();
  double scale = 1.0;
  /// The points span less than a plane (collinear/identical): the rotation about the line is
  /// not determined; the result is still a least-squares minimiser of the position error.
  bool degenerate = false;

  /// Apply to a point of the estimate's world frame.
  Vec3 apply(const Vec3& p) const { return scale * (rotation * p) + translation; }
  /// Apply to a pose T_estworld_body: rotation R * R_body, position apply(p) (scale kept out of
  /// the rotation).
  Pose3 apply(const Pose3& pose) const;
};

/**
 * Umeyama's least-squares similarity from `src` to `dst` (paired points).
 * Errors: different sizes, fewer than 3 pairs, non-finite points, identical source points
 * when a scale is requested.
 */
Alignment umeyama(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, bool with_scale);

/**
 * Alignment of matched trajectories (gt[k] pairs with est[k]) under `mode`.
 * None needs >= 1 pair, FirstPose >= 1, SE3/Sim3 >= 3.
 */
Alignment alignTrajectories(const Trajectory& gt, const Trajectory& est, AlignmentMode mode);

/// The estimate with the alignment applied to every pose (stamps unchanged).
Trajectory applyAlignment(const Alignment& alignment, const Trajectory& est);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
