#include "dynamic_fusion_slam/core/fusion/graph_node.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"

namespace dynamic_fusion_slam {
namespace core {

NodeBlock packNode(const NavState& s) {
  NodeBlock b{};
  Eigen::Map<Vec3>(b.data() + kNodeP) = s.pose.translation();
  Eigen::Map<Eigen::Quaterniond>(b.data() + kNodeQ) = Eigen::Quaterniond(s.pose.linear()).normalized();
  Eigen::Map<Vec3>(b.data() + kNodeV) = s.velocity;
  Eigen::Map<Vec3>(b.data() + kNodeBg) = s.gyro_bias;
  Eigen::Map<Vec3>(b.data() + kNodeBa) = s.accel_bias;
  return b;
}

NavState unpackNode(const double* block, double t) {
  NavState s;
  s.t = t;
  s.pose = Pose3::Identity();
  s.pose.translation() = Eigen::Map<const Vec3>(block + kNodeP);
  s.pose.linear() = Eigen::Map<const Eigen::Quaterniond>(block + kNodeQ).normalized().toRotationMatrix();
  s.velocity = Eigen::Map<const Vec3>(block + kNodeV);
  s.gyro_bias = Eigen::Map<const Vec3>(block + kNodeBg);
  s.accel_bias = Eigen::Map<const Vec3>(block + kNodeBa);
  return s;
}

Eigen::Matrix<double, 4, 3> quaternionPlusJacobian(const double* q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  Eigen::Matrix<double, 4, 3> J;
  J << w, -z, y,
       z, w, -x,
       -y, x, w,
       -x, -y, -z;
  return 0.5 * J;
}

bool NavStateManifold::Plus(const double* x, const double* delta, double* out) const {
  for (int i = 0; i < 3; ++i) out[kNodeP + i] = x[kNodeP + i] + delta[kErrP + i];
  for (int i = 0; i < 3; ++i) out[kNodeV + i] = x[kNodeV + i] + delta[kErrV + i];
  for (int i = 0; i < 3; ++i) out[kNodeBg + i] = x[kNodeBg + i] + delta[kErrBg + i];
  for (int i = 0; i < 3; ++i) out[kNodeBa + i] = x[kNodeBa + i] + delta[kErrBa + i];
  const Eigen::Map<const Vec3> dphi(delta + kErrR);
  const double angle = dphi.norm();
  Eigen::Quaterniond dq = Eigen::Quaterniond::Identity();
  if (angle > 1e-12) dq = Eigen::Quaterniond(Eigen::AngleAxisd(angle, dphi / angle));
  const Eigen::Map<const Eigen::Quaterniond> q(x + kNodeQ);
  Eigen::Map<Eigen::Quaterniond>(out + kNodeQ) = (q * dq).normalized();
  return true;
}

bool NavStateManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, kNodeSize, kNodeTangent, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.block<3, 3>(kNodeP, kErrP).setIdentity();
  J.block<4, 3>(kNodeQ, kErrR) = quaternionPlusJacobian(x + kNodeQ);
  J.block<3, 3>(kNodeV, kErrV).setIdentity();
  J.block<3, 3>(kNodeBg, kErrBg).setIdentity();
  J.block<3, 3>(kNodeBa, kErrBa).setIdentity();
  return true;
}

bool NavStateManifold::Minus(const double* y, const double* x, double* out) const {
  for (int i = 0; i < 3; ++i) out[kErrP + i] = y[kNodeP + i] - x[kNodeP + i];
  for (int i = 0; i < 3; ++i) out[kErrV + i] = y[kNodeV + i] - x[kNodeV + i];
  for (int i = 0; i < 3; ++i) out[kErrBg + i] = y[kNodeBg + i] - x[kNodeBg + i];
  for (int i = 0; i < 3; ++i) out[kErrBa + i] = y[kNodeBa + i] - x[kNodeBa + i];
  const Eigen::Map<const Eigen::Quaterniond> qy(y + kNodeQ);
  const Eigen::Map<const Eigen::Quaterniond> qx(x + kNodeQ);
  Eigen::Map<Vec3>(out + kErrR) = logSO3((qx.conjugate() * qy).normalized().toRotationMatrix());
  return true;
}

bool NavStateManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, kNodeTangent, kNodeSize, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.block<3, 3>(kErrP, kNodeP).setIdentity();
  // PlusJacobian's quaternion block has orthogonal columns of norm 1/2: its pseudo-inverse is
  // 4 J^T.
  J.block<3, 4>(kErrR, kNodeQ) = 4.0 * quaternionPlusJacobian(x + kNodeQ).transpose();
  J.block<3, 3>(kErrV, kNodeV).setIdentity();
  J.block<3, 3>(kErrBg, kNodeBg).setIdentity();
  J.block<3, 3>(kErrBa, kNodeBa).setIdentity();
  return true;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
