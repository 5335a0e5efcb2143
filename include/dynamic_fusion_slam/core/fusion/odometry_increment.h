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
 * The increment T_body(a)_body(b) = a.pose^-1 * b.pose over [a.t, b.t], with a diagonal
 * covariance built per axis:
 * - an axis the odometer measures (variance below 1e2 in both readings): the growth of the
 *   reported variance (clamped at 0), plus (1% of the step's length, or of its rotation angle)^2,
 *   plus 1e-6 m^2/s (rad^2/s) times the step's duration. The constant part of the floor is a
 *   rate, so it does not make a stretch of odometry worth less when the odometer reports more
 *   often (it was 1e-6 per increment: 20x the sim's own yaw noise at 50 Hz), and odometry
 *   reporting a constant or zero covariance still gives a positive-definite one.
 * - an axis it does not measure (ROS convention: a huge variance, e.g. z, roll and pitch of a
 *   planar odometer): 1e-6 m^2 (rad^2) per increment, plus (1% of d)^2 on translation. This keeps
 *   the planar odometer's implicit "no motion along it" as a weak constraint per increment.
 */
SensorMeasurement odometryIncrement(const OdometryReading& a, const OdometryReading& b,
                                    const std::string& sensor_id);

}  // namespace core
}  // namespace dynamic_fusion_slam
