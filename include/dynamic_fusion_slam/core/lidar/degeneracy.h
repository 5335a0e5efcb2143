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
 *  - Covariance: sigma^2 H^-1 with sigma^2 the residual variance; the information of
 *    degenerate directions is clamped to 1/degenerate_variance so they show as LARGE variance.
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
  /// Per-axis standard deviations added to sigma^2 H^-1: the systematic errors the residual
  /// statistics do not show (correlated residuals, map discretisation). Measured on the
  /// simulator: per-sweep errors of 7.5 mm / 0.15 deg RMS where sigma^2 H^-1 alone said 1.8 mm
  /// (normalised error squared 74 per dimension).
  double floor_translation_sigma = 0.008;  ///< [m]
  double floor_rotation_sigma = 0.0025;    ///< [rad]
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
 * Covariance (trans, rot) = sigma^2 H^-1 with the degenerate directions' information clamped;
 * @p residual_sigma [m] is floored at opt.min_residual_sigma. Always symmetric positive definite.
 */
Mat6 covarianceFromHessian(const DegeneracyAnalysis& a, double residual_sigma,
                           const DegeneracyOptions& opt);

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
