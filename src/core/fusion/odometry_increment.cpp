#include "dynamic_fusion_slam/core/fusion/odometry_increment.h"

#include <Eigen/Geometry>

#include <algorithm>

namespace dynamic_fusion_slam {
namespace core {

namespace {
// See the header for what each term stands for.
constexpr double kUnmeasuredVariance = 1e2;   // at or above: the odometer does not measure it
constexpr double kUnmeasuredFloor = 1e-6;     // [m^2] or [rad^2] per increment
constexpr double kProportionalFloor = 1e-4;   // (1% of the step's length or angle)^2
constexpr double kRateFloor = 1e-6;           // [m^2/s] or [rad^2/s]
}  // namespace

SensorMeasurement odometryIncrement(const OdometryReading& a, const OdometryReading& b,
                                    const std::string& sensor_id) {
  SensorMeasurement m;
  m.sensor_id = sensor_id;
  m.kind = SensorKind::Odometry;
  m.t_start = a.t;
  m.t_end = b.t;
  m.absolute = false;
  m.pose = a.pose.inverse() * b.pose;
  const double dt = std::max(0.0, b.t - a.t);
  const double d = m.pose.translation().norm();
  const double angle = Eigen::AngleAxisd(m.pose.linear()).angle();
  Mat6 cov = Mat6::Zero();
  for (int i = 0; i < 6; ++i) {
    const double step = i < 3 ? d : angle;
    const double proportional = kProportionalFloor * step * step;
    if (!(a.covariance(i, i) < kUnmeasuredVariance && b.covariance(i, i) < kUnmeasuredVariance)) {
      cov(i, i) = kUnmeasuredFloor + (i < 3 ? proportional : 0.0);
      continue;
    }
    cov(i, i) = std::max(0.0, b.covariance(i, i) - a.covariance(i, i)) + proportional +
                kRateFloor * dt + 1e-12;
  }
  m.covariance = cov;
  return m;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
