/**
 * @file ate.h
 * @brief Absolute trajectory error (ATE) after alignment.
 *
 * For matched pairs k (ground truth T_gt_k, estimate T_est_k) and an alignment A
 * (x -> s R x + t, see alignment.h): the translational error e_k = || p_gt_k - A(p_est_k) || [m]
 * and the rotational error r_k = angle(R_gt_k^T * R * R_est_k) [deg]. RMSE = sqrt(mean e_k^2);
 * std is the population standard deviation (as evo reports it).
 */
#pragma once

#include "dynamic_fusion_slam/core/eval/alignment.h"
#include "dynamic_fusion_slam/core/types.h"

#include <cstddef>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// Summary statistics of a set of non-negative errors.
struct ErrorStats {
  std::size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
  double std = 0.0;   ///< population standard deviation
};

/// Statistics of `values` (non-finite values are ignored; all zero when none remain).
ErrorStats computeStats(const std::vector<double>& values);

/// ATE result.
struct AteResult {
  bool ok = false;
  std::string error;
  ErrorStats translation;                 ///< [m]
  ErrorStats rotation_deg;                ///< [deg]
  std::vector<double> translation_errors; ///< e_k per pair [m]
  std::vector<double> rotation_errors_deg;///< r_k per pair [deg]
};

/// Rotation angle of R in [0, pi] [rad], robust near 0 and pi.
double rotationAngle(const Mat3& R);

/**
 * ATE of matched trajectories under `alignment` (the est poses are in the estimate's world
 * frame; the alignment maps them). Errors: length mismatch, no pairs, alignment not ok.
 */
AteResult computeAte(const Trajectory& gt, const Trajectory& est, const Alignment& alignment);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
