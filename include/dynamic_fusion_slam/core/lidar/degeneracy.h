/**
 * @file degeneracy.h
 * @brief Covariance and degeneracy of a registration from its Gauss-Newton Hessian
 * H = J^T W J (J w.r.t. the right perturbation (d_trans, d_rot) in the body frame, W the
 * robust-loss weights).
 *
 * The rotational block is made commensurate with the translation by a length L (RMS range of
 * the points): x_n = (d_trans, L * d_rot) [m], H_n = D H D with D = diag(1,1,1,1/L,1/L,1/L).
 * A direction (eigenvector of H_n) is degenerate when its eigenvalue is below
 * degenerate_ratio * lambda_max (Zhang, Kaess, Singh 2016, with a relative threshold).
 *  - Covariance: K^1/2 (sigma^2 H^-1) K^1/2 with sigma^2 the residual variance and
 *    K = diag(k_t, k_t, k_t, k_r, k_r, k_r) the variance scales; the information of degenerate
 *    directions is clamped to 1/degenerate_variance (before the scales) so they show as LARGE
 *    variance. The scales account for the residuals not being independent (source points share
 *    map patches, the map carries the noise and deskew errors of its keyframes): sigma^2 H^-1
 *    alone is ~60 times too small in variance on the simulator, the rotation more than the
 *    translation.
 *  - Partial degeneracy (measure strictly between 0 and 1: not clamped, not remapped): the
 *    variance along the degenerate direction (translation) is multiplied by
 *    (well_ratio / r)^partial_variance_exponent, r = lambda_min / lambda_max, i.e. it grows
 *    continuously with the measure from 1 at measure 0. In the simulator's corridor the weak
 *    (spurious) along-axis constraints of such sweeps (measure ~0.55-0.9) give errors of
 *    ~0.16 m RMS against a stated 2 cm; the factor makes the stated sigma ~10 cm.
 *  - Remapping: the projector onto the well-constrained subspace keeps the solution at the
 *    initial guess along the degenerate directions.
 *  - Degeneracy measure in [0,1]: 0 when lambda_min/lambda_max >= well_ratio, 1 when it is
 *    <= degenerate_ratio, log-linear between.
 *  - Degenerate direction: the eigenvector of the smallest eigenvalue of the translational
 *    Schur complement H_tt - H_tr H_rr^-1 H_rt (translation with the rotation re-optimised),
 *    a unit vector in the body frame; zero when the measure is 0.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <array>
#include <string>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// Thresholds of the degeneracy analysis.
struct DegeneracyOptions {
  double degenerate_ratio = 3e-3;   ///< eigenvalue / max below this: degenerate (clamped, remapped)
  double well_ratio = 3e-2;         ///< eigenvalue / max above this: measure 0
  double degenerate_variance = 1e2; ///< [m^2] (rad^2 * L^2) variance given to degenerate directions
  double min_residual_sigma = 0.01; ///< [m] floor of the residual sigma used to scale H^-1
  /// Variance inflation of sigma^2 H^-1 (dimensionless, >= 1) for the translation (k_t) and
  /// the rotation (k_r): the residuals are correlated, so the Hessian overstates the
  /// information. Calibrated with test_lidar_sim_consistency on indoor_hall (fault-free, IMU
  /// deskew): NEES/dof of sigma^2 H^-1 alone 60, per axis ~17 (translation) and ~78 (rotation).
  double variance_scale_translation = 20.0;
  double variance_scale_rotation = 80.0;
  /// Per-axis standard deviations added to the scaled covariance (a small safety margin; it
  /// used to be 8 mm / 0.0025 rad standing in for the missing variance_scale, which made the
  /// covariance ~3x too large in variance on fault-free data and blind to the scan geometry).
  double floor_translation_sigma = 0.001;  ///< [m]
  double floor_rotation_sigma = 0.0002;    ///< [rad]
  /// Variance growth of partially degenerate directions (file comment); 0: off. Calibrated
  /// with test_lidar_sim_corridor: 2.1 covers 95 % of the along-axis errors within 3 sigma.
  double partial_variance_exponent = 2.5;
  std::string validate() const;     ///< empty when valid
};

/// The analysis of one Hessian.
struct DegeneracyAnalysis {
  std::array<double, 6> eigenvalues{{0, 0, 0, 0, 0, 0}};  ///< of H_n, ascending [dimensionless]
  Mat6 eigenvectors = Mat6::Identity();                    ///< columns, normalised coordinates
  std::array<bool, 6> degenerate{{false, false, false, false, false, false}};
  int degenerate_count = 0;
  double degeneracy = 0.0;             ///< [0, 1]
  Vec3 degenerate_direction = Vec3::Zero();  ///< unit, body frame (0 when degeneracy == 0)
  double length_scale = 1.0;           ///< L [m]
  Mat6 projector = Mat6::Identity();   ///< onto the well-constrained subspace, physical coordinates
};

/// Analyses @p H (physical units, (trans, rot) order) with length scale @p L [m].
DegeneracyAnalysis analyseHessian(const Mat6& H, double L, const DegeneracyOptions& opt);

/**
 * Covariance (trans, rot) = K^1/2 sigma^2 H^-1 K^1/2 (+ the floors) with the degenerate
 * directions' information clamped (file comment);
 * @p residual_sigma [m] is floored at opt.min_residual_sigma. Always symmetric positive definite.
 */
Mat6 covarianceFromHessian(const DegeneracyAnalysis& a, double residual_sigma,
                           const DegeneracyOptions& opt);

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
