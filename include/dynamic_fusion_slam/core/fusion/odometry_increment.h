/**
 * @file odometry_increment.h
 * @brief Turns two consecutive absolute odometry poses (wheels or any external odometer)
 * into one relative measurement of the body motion between them.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <string>

namespace dynamic_fusion_slam {
namespace core {

/// One absolute odometry reading: T_odom_body at t with its 6x6 covariance.
struct OdometryReading {
  double t = 0.0;
  Pose3 pose = Pose3::Identity();
  Mat6 covariance = Mat6::Zero();
};

/**
 * The increment T_body(a)_body(b) = a.pose^-1 * b.pose over [a.t, b.t]. Its covariance is the
 * growth of the absolute covariance (diagonal, clamped at 0) plus a floor of
 * (1e-6 + 1e-4 d^2) m^2 and 1e-6 rad^2 for a step of length d, so that odometry reporting a
 * constant or zero covariance still gives a positive-definite one.
 */
SensorMeasurement odometryIncrement(const OdometryReading& a, const OdometryReading& b,
                                    const std::string& sensor_id);

}  // namespace core
}  // namespace dynamic_fusion_slam
