/**
 * @file graph_factors.h
 * @brief The residuals of the sliding-window graph (the paper's Eq. 1) as Ceres cost
 * functions over node blocks (graph_node.h). Every residual is whitened (multiplied by the
 * square-root information of its covariance), so the robust loss of Eq. 4 and the reliability
 * weights of Eq. 2 act on residuals in standard deviations.
 *
 * - IMU preintegration factor (15): residual15() of ImuPreintegration, between nodes i and j.
 * - Relative-pose factor (6): a front-end's T_a_b against the nodes, error
 *   E = Z^-1 T_a^-1 T_b as (translation of E, Log of its rotation), i.e. in the body frame at
 *   t_end, the frame of the measurement covariance (types.h).
 * - Anchored pose factor (6): the same with T_a a constant (a node already marginalised, or
 *   the identity for an absolute measurement T_map_body).
 * - Motion-model factor (15): constant velocity and constant biases between two nodes, the
 *   stand-in for the IMU when it is not used or has a gap.
 * - Velocity-decay factor (3): the conservative mode's motion prior on the unobserved
 *   directions (fault_mode.h).
 */
#pragma once

#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"
#include "dynamic_fusion_slam/core/types.h"

#include <ceres/cost_function.h>

#include <Eigen/Core>

namespace dynamic_fusion_slam {
namespace core {

/**
 * S with S^T S = cov^-1 (S = L^-1 of the Cholesky factor cov = L L^T). Falls back
 * to an eigen decomposition with eigenvalues floored at 1e-12 of the largest when the
 * covariance is only semi-definite. Empty matrix when it is not finite or not square.
 */
Eigen::MatrixXd sqrtInformation(const Eigen::MatrixXd& cov);

/// The unwhitened relative-pose error of the file comment (x y z rx ry rz).
Vec6 relativePoseError(const Pose3& Z, const Pose3& T_a, const Pose3& T_b);

/**
 * IMU factor of @p pre (integrated between the two nodes' stamps, linearised at pre's biases).
 * @p covariance_scale (> 0) multiplies the preintegration covariance (a noisy IMU);
 * @p bias_info_scale multiplies the information of the two bias-drift rows (the conservative
 * mode's bias hold uses > 1). nullptr when the covariance cannot be inverted.
 */
ceres::CostFunction* makeImuFactor(const ImuPreintegration& pre, double covariance_scale = 1.0,
                                   double bias_info_scale = 1.0);

/// Relative-pose factor between two nodes; nullptr on a bad covariance.
ceres::CostFunction* makeRelativePoseFactor(const Pose3& Z, const Mat6& covariance);

/// Pose factor on one node with a constant start pose @p T_anchor; nullptr on a bad covariance.
ceres::CostFunction* makeAnchoredPoseFactor(const Pose3& T_anchor, const Pose3& Z,
                                            const Mat6& covariance);

/// Standard deviations of the motion model (per sqrt(second) of the interval, see below).
struct MotionModelSigmas {
  double accel = 2.0;        ///< white acceleration [m/s^2/sqrt(Hz)] driving v and p
  double rotation = 1.0;     ///< rotation change [rad/s]: sigma = rotation * dt
  double gyro_bias = 1e-3;   ///< bias random walk [rad/s/sqrt(s)]
  double accel_bias = 1e-2;  ///< [m/s^2/sqrt(s)]
};

/// Motion-model factor over @p dt [s] (> 0); nullptr when dt <= 0 or a sigma <= 0.
ceres::CostFunction* makeMotionModelFactor(double dt, const MotionModelSigmas& sigmas);

/**
 * Velocity-decay factor: r = U (v_j - (I - (1 - retain) U) v_i) / sigma with U the projector
 * on the unobserved directions in the world frame and retain = exp(-decay dt).
 */
ceres::CostFunction* makeVelocityDecayFactor(const Mat3& unobserved_world, double retain,
                                             double sigma);

/**
 * Holds a block that only stands for a pose (a chain frame, sliding_window_graph.h) at zero
 * velocity and biases: r = x[v, bg, ba] (9), unit weight, so those components are determined.
 */
ceres::CostFunction* makePoseOnlyHoldFactor();

}  // namespace core
}  // namespace dynamic_fusion_slam
