/**
 * @file indices.h
 * @brief The paper's evaluation indices ICI, ATI and FTS (its Eqs. 10-12).
 *
 * The paper's text is not available to the project; these are the PROJECT'S DEFINITIONS
 * (also in docs/metrics.md):
 *
 * - ICI, Integrity Consistency Index: the share of evaluated poses whose position error is
 *   inside the estimator's own 3-sigma bound, i.e. NEES_k = e_k^T Sigma_k^-1 e_k <= 14.16
 *   with e_k = p_gt_k - A(p_est_k) and Sigma_k = s^2 R C_k R^T the reported 3x3 position
 *   covariance C_k mapped by the alignment A (s, R, t). 14.16 = chi2_3^-1(0.9973), the
 *   3-dof quantile of the 3-sigma probability 0.9973 (chi2_3^-1(0.997) itself is 13.93).
 *   A pose is evaluated when a covariance has its stamp (within a tolerance); a covariance
 *   that is not positive definite counts as inconsistent. 1 = perfectly consistent.
 * - ATI, Adaptive Tracking Index: tracking_rate * exp(-ATE_rmse / d_ref),
 *   d_ref = 0.01 * ground-truth path length [m]. 1 = always tracking with no error.
 * - FTS, Fault Tolerance Score: the mean over the fault windows of
 *   tracking_rate_within([t0, t1 + H frames]) * (1 - min(recovery_frames, H) / H), H = 40,
 *   a recovery of -1 (never) scoring 0. 1 = no loss and instant recovery.
 */
#pragma once

#include "dynamic_fusion_slam/core/eval/alignment.h"
#include "dynamic_fusion_slam/core/eval/covariance_io.h"
#include "dynamic_fusion_slam/core/types.h"

#include <cstddef>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// chi2 quantile with 3 degrees of freedom at the 3-sigma probability 0.9973.
constexpr double kChi2ThreeDofThreeSigma = 14.156413609126675;

/// NEES e^T C^-1 e of a position error under covariance C; +inf when C is not positive definite.
double positionNees(const Vec3& error, const Mat3& covariance);

/// Options of computeIci().
struct IciOptions {
  double nees_threshold = kChi2ThreeDofThreeSigma;  ///< consistent when NEES <= this
  double stamp_tolerance = 1e-4;                    ///< covariance-to-estimate stamp match [s]

  /// Empty when usable, otherwise what is wrong.
  std::string validate() const;
};

/// Result of computeIci().
struct IciResult {
  bool ok = false;
  std::string error;
  double ici = 0.0;              ///< consistent / evaluated, [0, 1]
  std::size_t evaluated = 0;
  std::size_t consistent = 0;
  std::size_t not_positive_definite = 0;  ///< counted as inconsistent
  std::size_t without_covariance = 0;     ///< pairs with no covariance at their stamp
  double mean_nees = 0.0;        ///< mean NEES over the positive-definite evaluated poses
};

/**
 * ICI over matched pairs. `est_stamps[k]` is the estimate's own stamp of pair k (as written
 * in the .cov file, i.e. before any time offset); `covariances` increasing in stamp.
 * Errors: size mismatch, invalid options, alignment not ok, no pair with a covariance.
 */
IciResult computeIci(const Trajectory& gt, const Trajectory& est,
                     const std::vector<double>& est_stamps,
                     const std::vector<StampedCovariance>& covariances, const Alignment& alignment,
                     const IciOptions& options = IciOptions());

/**
 * ATI = tracking_rate * exp(-ate_rmse / (0.01 * path_length)). NaN when path_length <= 0 or
 * an input is not finite (the index is undefined for a ground truth that does not move).
 */
double computeAti(double tracking_rate, double ate_rmse, double path_length);

/// One fault's inputs to FTS.
struct FaultOutcome {
  double tracking_rate_within = 0.0;  ///< tracking rate over [t0, t1 + horizon frames]
  int recovery_frames = -1;           ///< -1: never recovered
};

/// Number of frames after a fault that FTS looks at (H).
constexpr int kFtsHorizonFrames = 40;

/**
 * FTS = mean over faults of tracking_rate_within * (1 - min(recovery, H) / H); a recovery of
 * -1 scores 0. NaN when `faults` is empty or horizon < 1.
 */
double computeFts(const std::vector<FaultOutcome>& faults, int horizon = kFtsHorizonFrames);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
