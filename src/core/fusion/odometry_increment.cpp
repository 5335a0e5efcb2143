#include "dynamic_fusion_slam/core/fusion/odometry_increment.h"

#include <algorithm>

namespace dynamic_fusion_slam {
namespace core {

SensorMeasurement odometryIncrement(const OdometryReading& a, const OdometryReading& b,
                                    const std::string& sensor_id) {
  SensorMeasurement m;
  m.sensor_id = sensor_id;
  m.kind = SensorKind::Odometry;
  m.t_start = a.t;
  m.t_end = b.t;
  m.absolute = false;
  m.pose = a.pose.inverse() * b.pose;
  const double d = m.pose.translation().norm();
  Mat6 cov = Mat6::Zero();
  cov.diagonal() << Vec3::Constant(1e-6 + 1e-4 * d * d), Vec3::Constant(1e-6);
  for (int i = 0; i < 6; ++i) cov(i, i) += std::max(0.0, b.covariance(i, i) - a.covariance(i, i));
  m.covariance = cov;
  return m;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
