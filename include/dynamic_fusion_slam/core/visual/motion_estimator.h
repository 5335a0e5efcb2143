/**
 * @file motion_estimator.h
 * @brief Camera motion from 3D-2D correspondences: PnP RANSAC, Ceres refinement with a robust
 * loss, the reprojection-error test on every feature, covariance from the refinement Hessian
 * and the well-conditioning check.
 *
 * Frames: points are given in a reference camera frame `ref` (e.g. the keyframe); the pixels
 * are observations in the current camera `cur`. The estimate is T_ref_cur. The covariance is
 * 6x6 (x y z rx ry rz) as a right perturbation of T_ref_cur, i.e. in the current camera frame:
 * T = T_ref_cur * [Exp(phi) | rho] with (rho, phi) ~ N(0, covariance).
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"
#include "dynamic_fusion_slam/core/visual/camera_model.h"

#include <opencv2/core.hpp>

#include <array>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

/// Tunables of the motion estimate.
struct MotionEstimatorOptions {
  int min_correspondences = 12;        ///< fewer: no estimate
  double ransac_threshold_px = 2.0;    ///< PnP RANSAC inlier threshold [px]
  int ransac_iterations = 100;
  double ransac_confidence = 0.99;
  double reprojection_threshold_px = 2.0;  ///< the per-feature reprojection test [px]
  int refinement_rounds = 2;           ///< refine / test / refine cycles
  double huber_delta_px = 1.0;         ///< robust loss scale [px]
  int max_solver_iterations = 15;
  double min_pixel_sigma = 0.3;        ///< nominal pixel noise of the covariance [px]; the
                                       ///< covariance is widened when residuals are larger
  int min_inliers = 15;                ///< well-conditioning: at least this many inliers
  double min_inlier_ratio = 0.3;       ///< well-conditioning: inliers / correspondences
  double min_inlier_coverage = 0.15;   ///< well-conditioning: share of coverage cells with inliers
  int coverage_rows = 4;               ///< grid for the inlier coverage
  int coverage_cols = 4;
  double max_condition = 1e4;          ///< well-conditioning: max eigenvalue ratio of the
                                       ///< translation and rotation blocks (Schur complements)
  double weak_direction_weight = 0.05;  ///< residual component along an observation's weak
                                       ///< direction (if given) is scaled by this, in (0,1]
  std::string validate() const;
};

/// Result of one estimate.
struct MotionEstimate {
  bool solved = false;                 ///< a pose was computed
  bool well_conditioned = false;       ///< solved and passes every conditioning check
  std::string reason;                  ///< why not solved / not well conditioned
  Pose3 T_ref_cur = Pose3::Identity();
  Mat6 covariance = Mat6::Identity();  ///< right perturbation of T_ref_cur (current frame)
  Mat6 information = Mat6::Zero();     ///< sum J^T W J (the inverse of covariance)
  std::vector<bool> inliers;           ///< per correspondence, after the reprojection test
  std::vector<double> errors_px;       ///< final reprojection error per correspondence [px]
  int inlier_count = 0;
  double inlier_ratio = 0.0;
  double residual_rms_px = 0.0;        ///< RMS reprojection error of the inliers [px]
  double inlier_coverage = 0.0;
  double sigma_px = 0.0;               ///< residual sigma per axis estimated from the inliers [px]
  std::array<double, 6> hessian_eigenvalues{{0, 0, 0, 0, 0, 0}};  ///< of `information`, ascending
  double condition = 0.0;              ///< max of the two block condition numbers
  double degeneracy = 0.0;             ///< 1 - sqrt(min/max) eigenvalue of the translation block
  Vec3 degenerate_direction = Vec3::Zero();  ///< least constrained translation (current frame)
};

/// PnP + refinement, stateless apart from its options.
class MotionEstimator {
 public:
  explicit MotionEstimator(const MotionEstimatorOptions& options = MotionEstimatorOptions())
      : options_(options) {}
  /**
   * @param points_ref 3D points in the reference camera frame [m]
   * @param pixels_cur their observations in the current (rectified) image [px]
   * @param K rectified intrinsics
   * @param T_ref_cur_guess prior (used to seed RANSAC and as fallback)
   * @param point_cov_ref optional covariance of each point [m^2] in the reference frame; it is
   *        propagated into the pixel noise of the covariance (not into the estimate), so that
   *        triangulation error is accounted for: W_i = (sigma^2 I + J_p S_i J_p^T)^-1.
   * @param weak_dir_cur optional unit image direction per observation along which its pixel is
   *        unreliable (zero: none), e.g. along a straight edge the KLT window straddles; the
   *        residual component along it is scaled by weak_direction_weight in the refinement
   *        and its noise widened by 1 / weight^2 in the covariance.
   */
  MotionEstimate estimate(const std::vector<Vec3>& points_ref,
                          const std::vector<cv::Point2f>& pixels_cur, const PinholeIntrinsics& K,
                          const Pose3& T_ref_cur_guess = Pose3::Identity(),
                          const std::vector<Mat3>* point_cov_ref = nullptr,
                          const std::vector<Eigen::Vector2d>* weak_dir_cur = nullptr) const;
  const MotionEstimatorOptions& options() const { return options_; }

 private:
  MotionEstimatorOptions options_;
};

/// Covariance of a right perturbation mapped through T_a_b: for T_a_c' = T_a_c Exp(d_c),
/// T_b0_b1 = T_bc T_c0_c1 T_cb is perturbed on the right by Ad(T_bc) d_c; returns
/// Ad cov Ad^T with Ad = [[R, [t]x R], [0, R]] of T_bc (order x y z rx ry rz).
Mat6 transformCovariance(const Mat6& cov, const Pose3& T_bc);

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
