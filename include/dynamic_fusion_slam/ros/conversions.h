/**
 * @file conversions.h
 * @brief Conversions between ROS messages and the ROS-free core types. The only place where
 * a ros::Time becomes a double or a geometry_msgs pose becomes an Eigen transform.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/estimator.h"
#include "dynamic_fusion_slam/core/types.h"

#include <dynamic_fusion_slam/SensorHealth.h>
#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <dynamic_fusion_slam/SensorWeights.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/Imu.h>

#include <string>

namespace dynamic_fusion_slam {
namespace conversions {

/// Seconds as double from a ros::Time, and back (rounded to the nanosecond).
double toSec(const ros::Time& t);
ros::Time toRosTime(double t);

core::Pose3 fromMsg(const geometry_msgs::Pose& msg);
geometry_msgs::Pose toPoseMsg(const core::Pose3& pose);
core::Pose3 fromMsg(const geometry_msgs::Transform& msg);
geometry_msgs::Transform toTransformMsg(const core::Pose3& pose);

/// Row-major 36-element ROS covariance <-> Mat6 (same (x y z rx ry rz) order).
core::Mat6 covarianceFromMsg(const boost::array<double, 36>& cov);
boost::array<double, 36> covarianceToMsg(const core::Mat6& cov);

/// IMU message -> sample in the IMU frame (orientation ignored; REP-145).
core::ImuSample fromMsg(const sensor_msgs::Imu& msg);

core::SensorMeasurement fromMsg(const dynamic_fusion_slam::SensorMeasurement& msg);
/// @p frame_id is the body frame written into the header.
dynamic_fusion_slam::SensorMeasurement toMsg(const core::SensorMeasurement& m,
                                             const std::string& frame_id);

/// Two consecutive odometry messages -> relative measurement (core::odometryIncrement).
core::SensorMeasurement relativeFromOdometry(const nav_msgs::Odometry& previous,
                                             const nav_msgs::Odometry& current,
                                             const std::string& sensor_id);

/// Weights and health messages from the estimator status.
dynamic_fusion_slam::SensorWeights toWeightsMsg(const core::FusionStatus& status,
                                                const std::string& frame_id);
dynamic_fusion_slam::SensorHealth toHealthMsg(const core::FusionStatus& status,
                                              const std::string& frame_id);

/// nav_msgs/Odometry of a state (pose in @p world_frame, twist in @p body_frame).
nav_msgs::Odometry toOdometryMsg(const core::NavState& state, const core::Mat6& covariance,
                                 const std::string& world_frame, const std::string& body_frame);

}  // namespace conversions
}  // namespace dynamic_fusion_slam
