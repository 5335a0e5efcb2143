/**
 * @file local_fit.h
 * @brief Geometric consistency checks on a small neighbourhood of map points (eigenvalues of
 * its scatter matrix): does it fit a plane (one small eigenvalue) or a line (one dominant
 * eigenvalue)? Used to accept or drop a feature's correspondence.
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_types.h"
#include "dynamic_fusion_slam/core/types.h"

#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// Thresholds of the consistency tests.
struct LocalFitOptions {
  double plane_eigen_ratio = 0.05;  ///< plane if lambda_min < this * lambda_mid
  double plane_min_spread = 0.02;   ///< and lambda_mid > this * lambda_max (not collinear)
  double plane_max_distance = 0.05; ///< [m] and every neighbour within this of the plane
  double line_eigen_ratio = 10.0;   ///< line if lambda_max > this * lambda_mid
  double line_max_distance = 0.1;   ///< [m] and every neighbour within this of the line
};

/// A fitted plane n.x + d = 0 (|n| = 1).
struct PlaneFit {
  bool ok = false;
  Vec3 normal = Vec3::UnitZ();
  double d = 0.0;
};

/// A fitted line through @p point along unit @p direction.
struct LineFit {
  bool ok = false;
  Vec3 point = Vec3::Zero();
  Vec3 direction = Vec3::UnitX();
};

/// Plane through the points of @p cloud at @p indices (>= 3 points), with the eigen test.
PlaneFit fitPlane(const Cloud& cloud, const std::vector<int>& indices, const LocalFitOptions& opt);

/// Line through the points of @p cloud at @p indices (>= 2 points), with the eigen test.
LineFit fitLine(const Cloud& cloud, const std::vector<int>& indices, const LocalFitOptions& opt);

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
