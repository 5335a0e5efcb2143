/**
 * @file body_frame.h
 * @brief Re-expresses a front-end measurement made in a sensor frame in the robot's body frame
 * (base_link) with the rigid extrinsic T_base_sensor (from TF / the rig), so that the fusion
 * only ever sees body-frame motion. Used by the LiDAR nodelet and the offline pipeline alike.
 *
 * Relative: pose_b = T_bs * pose_s * T_bs^-1 (T_b0_b1 = T_bs T_s0_s1 T_sb).
 * Absolute: pose_b = pose_s * T_bs^-1 (T_map_base = T_map_sensor T_sensor_base).
 * Covariance (x y z rx ry rz, right perturbation): in both cases the sensor-frame perturbation
 * d_s becomes Ad(T_bs) d_s, so cov_b = Ad cov_s Ad^T with Ad = [[R, [t]x R], [0, R]].
 * quality.degenerate_direction is rotated by R_bs; the other figures are frame-free.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// The 6x6 adjoint of @p T (order x y z rx ry rz): maps a right perturbation of the sensor
/// frame to the body frame.
Mat6 adjoint(const Pose3& T);

/// cov_b = Ad(T_base_sensor) cov Ad(T_base_sensor)^T, symmetrised.
Mat6 covarianceToBody(const Mat6& cov, const Pose3& T_base_sensor);

/**
 * @p m (pose and covariance in the sensor frame) expressed in the body frame. An invalid
 * measurement keeps its (meaningless) pose untouched; times, ids and figures are copied.
 */
SensorMeasurement toBodyFrame(const SensorMeasurement& m, const Pose3& T_base_sensor);

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
