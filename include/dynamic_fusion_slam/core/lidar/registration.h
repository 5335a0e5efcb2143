/**
 * @file registration.h
 * @brief Feature registration with Ceres: point-to-line residuals for edges and
 * point-to-plane residuals for planar points against a FeatureMap, a robust loss, a few outer
 * iterations that re-find the correspondences, and the covariance and degeneracy analysis of
 * the solution (degeneracy.h).
 *
 * Pose: T_target_source (maps source points into the target frame), parameterised in Ceres
 * by a unit quaternion on ceres::EigenQuaternionManifold plus a translation.
 * Covariance: 6x6 in (x y z rx ry rz) of the right perturbation
 *   T = T_hat * (Exp(d_rot), d_trans), i.e. in the SOURCE frame (the body at the sweep end).
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/degeneracy.h"
#include "dynamic_fusion_slam/core/lidar/lidar_types.h"
#include "dynamic_fusion_slam/core/lidar/local_fit.h"
#include "dynamic_fusion_slam/core/lidar/local_map.h"
#include "dynamic_fusion_slam/core/types.h"

#include <string>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// Robust loss applied to each residual.
enum class RobustLoss { Huber, Cauchy };

/// Tunables of the registration.
struct RegistrationOptions {
  int max_iterations = 5;             ///< outer iterations (correspondences re-found each time)
  int solver_iterations = 3;          ///< Ceres LM iterations per outer iteration
  int knn = 8;                        ///< map neighbours per planar feature
  int knn_edge = 5;                   ///< map neighbours per edge feature
  /// [m] gate on the farthest of the knn neighbours, shrinking log-linearly from the initial
  /// to the final value over the first half of the outer iterations (coarse to fine).
  /// Defaults suit odometry (a good guess); scan-to-scan from identity wants wider initial gates.
  double initial_correspondence_distance = 1.0;
  double max_correspondence_distance = 1.0;
  /// [m] gate on the point-to-feature distance, shrinking the same way.
  double initial_point_to_plane = 0.5;
  double max_point_to_plane = 0.15;
  LocalFitOptions fit;                ///< plane / line consistency tests
  RobustLoss loss = RobustLoss::Huber;
  double loss_scale = 0.1;            ///< [m] Huber/Cauchy scale
  double inlier_distance = 0.1;       ///< [m] residual below this: inlier
  int min_correspondences = 30;       ///< fewer: registration fails
  double reuse_translation = 0.02;    ///< [m] keep the correspondences if the pose moved less
  double reuse_rotation = 0.002;      ///< [rad] ... and rotated less since they were found
  double convergence_translation = 5e-4;  ///< [m] stop when an outer step moves less
  double convergence_rotation = 5e-5;     ///< [rad]
  DegeneracyOptions degeneracy;       ///< eigen thresholds, clamping of the information
  bool use_edges = true;              ///< false: planar residuals only
  std::string validate() const;       ///< empty when valid
};

/// Outcome of one registration.
struct RegistrationResult {
  bool ok = false;
  std::string reason;                 ///< why ok is false
  Pose3 T_target_source = Pose3::Identity();
  Mat6 covariance = Mat6::Identity(); ///< see file comment; degenerate directions inflated
  DegeneracyAnalysis analysis;        ///< eigenvalues, degeneracy measure and direction
  int source_features = 0;            ///< edges + planes offered
  int edge_correspondences = 0;
  int plane_correspondences = 0;
  double inlier_ratio = 0.0;          ///< inliers / source features
  double residual_rms = 0.0;          ///< [m] RMS point-to-feature distance of correspondences
  int iterations = 0;                 ///< outer iterations run
  int searches = 0;                   ///< outer iterations that re-found the correspondences
  double search_ms = 0.0;             ///< [ms] wall time in the correspondence search (kd-tree + fits)
  double solve_ms = 0.0;              ///< [ms] wall time in the solver (problem set-up + Ceres)
};

/**
 * Registers the features @p source (source frame) to @p target starting at @p initial.
 * Never throws; ok=false with a reason on too few correspondences or a non-finite solution.
 * Along degenerate directions the solution stays at @p initial (solution remapping).
 */
RegistrationResult registerFeatures(const FeatureSet& source, const FeatureMap& target,
                                    const Pose3& initial, const RegistrationOptions& opt);

/**
 * Registers an unstructured cloud to another (no rings needed): both are voxel-downsampled
 * (@p source_voxel, @p target_voxel [m]) and registered point-to-plane with the same
 * machinery (planar consistency test on the target's neighbours). T_target_source.
 */
RegistrationResult registerClouds(const Cloud& source, const Cloud& target, const Pose3& initial,
                                  const RegistrationOptions& opt, double source_voxel = 0.5,
                                  double target_voxel = 0.25);

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
