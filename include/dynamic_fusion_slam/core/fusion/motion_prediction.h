/**
 * @file motion_prediction.h
 * @brief Covariance of a front-end's relative motion a -> b as the fusion predicts it: the
 * innovation covariance of the gate (Eq. 3) and of the Mahalanobis score (Eq. 2).
 *
 * Node a's pose is held (the measurement is relative to it); its velocity and bias
 * uncertainty (its marginal, else @p fallback) and the IMU noise over [ta, tb] are propagated
 * to node b by the unscented transform through the IMU dynamics (Eq. 5; 2L+1 sigma points,
 * unscented_transform.h), or by the linearised preintegration when the transform is switched
 * off or fails, or by the constant-velocity motion model when the IMU does not cover the
 * interval. The result is expressed like a relative pose error at b: translation in the body
 * frame at b, rotation as the rotation vector (x y z rx ry rz).
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/sliding_window_estimator.h"
#include "dynamic_fusion_slam/core/fusion/sliding_window_graph.h"

namespace dynamic_fusion_slam {
namespace core {

/**
 * @param imu_cov_scale the IMU noise inflation (measured / nominal, >= 1)
 * @param fallback node a's covariance when it has no marginal yet (the initial prior)
 * @param state_b the estimate at tb (its rotation turns the translation into the body frame)
 */
Mat6 predictRelativeMotionCovariance(const SlidingWindowGraph& graph, const SlidingWindowOptions& options,
                                     double imu_cov_scale, const Mat15& fallback, double ta, double tb,
                                     const NavState& state_b);

}  // namespace core
}  // namespace dynamic_fusion_slam
