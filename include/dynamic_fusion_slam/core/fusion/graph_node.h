/**
 * @file graph_node.h
 * @brief The state of one keyframe node of the sliding-window graph as a Ceres parameter
 * block, and its manifold.
 *
 * Block layout (16 doubles): position p [m, world] (0..2), orientation q of R_world_body as
 * an Eigen quaternion in storage order x, y, z, w (3..6), velocity v [m/s, world] (7..9),
 * gyro bias [rad/s] (10..12), accel bias [m/s^2] (13..15).
 *
 * Tangent (15): the error state of imu_preintegration.h in the kErr* order: position,
 * rotation as a right perturbation R = R_hat Exp(dphi), velocity, gyro bias, accel bias.
 * NavStateManifold::Plus is navStateRetract, Minus is navStateLocal (unscented_transform.h),
 * so the graph, the unscented transform and the preintegration share one error state.
 */
#pragma once

#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"
#include "dynamic_fusion_slam/core/types.h"

#include <ceres/manifold.h>

#include <array>

namespace dynamic_fusion_slam {
namespace core {

constexpr int kNodeSize = 16;     ///< ambient size of a node block
constexpr int kNodeTangent = 15;  ///< tangent size (the 15-dim error state)
constexpr int kNodeP = 0;
constexpr int kNodeQ = 3;
constexpr int kNodeV = 7;
constexpr int kNodeBg = 10;
constexpr int kNodeBa = 13;

using NodeBlock = std::array<double, kNodeSize>;

/// NavState -> block (the quaternion normalised, w >= 0 not enforced).
NodeBlock packNode(const NavState& s);
/// Block -> NavState with time @p t (the quaternion normalised).
NavState unpackNode(const double* block, double t);

/// 4x3 derivative of q (x) [Exp(dphi)] at dphi = 0 w.r.t. dphi, rows in (x, y, z, w) order.
Eigen::Matrix<double, 4, 3> quaternionPlusJacobian(const double* q_xyzw);

/// The 16 -> 15 manifold of the file comment.
class NavStateManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kNodeSize; }
  int TangentSize() const override { return kNodeTangent; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  /// 16x15 row-major.
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  /// 15x16 row-major, the pseudo-inverse of PlusJacobian (exact at y = x).
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
