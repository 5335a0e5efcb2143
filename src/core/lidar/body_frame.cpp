#include "dynamic_fusion_slam/core/lidar/body_frame.h"

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

namespace {
Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}
}  // namespace

Mat6 adjoint(const Pose3& T) {
  Mat6 A = Mat6::Zero();
  const Mat3 R = T.linear();
  A.block<3, 3>(0, 0) = R;
  A.block<3, 3>(0, 3) = skew(T.translation()) * R;
  A.block<3, 3>(3, 3) = R;
  return A;
}

Mat6 covarianceToBody(const Mat6& cov, const Pose3& T_base_sensor) {
  const Mat6 A = adjoint(T_base_sensor);
  const Mat6 c = A * cov * A.transpose();
  return 0.5 * (c + c.transpose());
}

SensorMeasurement toBodyFrame(const SensorMeasurement& m, const Pose3& T_base_sensor) {
  SensorMeasurement b = m;
  if (m.valid) {
    b.pose = m.absolute ? Pose3(m.pose * T_base_sensor.inverse())
                        : Pose3(T_base_sensor * m.pose * T_base_sensor.inverse());
  }
  b.covariance = covarianceToBody(m.covariance, T_base_sensor);
  b.quality.degenerate_direction = T_base_sensor.linear() * m.quality.degenerate_direction;
  return b;
}

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
