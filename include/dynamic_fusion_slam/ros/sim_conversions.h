/**
 * @file sim_conversions.h
 * @brief ROS messages from the simulator's core types (ROS layer). Simulation time t [s]
 * becomes the ROS stamp epoch + t (epoch > 0 so stamps are never zero).
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/sim_types.h"
#include "dynamic_fusion_slam/core/types.h"

#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <opencv2/core.hpp>

#include <string>

namespace dynamic_fusion_slam {
namespace sim_conversions {

/// Frame names written by the simulator (REP-105 map/odom/base_link).
struct SimFrames {
  std::string map = "map";
  std::string odom = "odom";
  std::string base = "base_link";
  std::string imu = "imu_link";
  std::string lidar = "lidar_link";
  std::string camera_left = "camera_left_optical";
  std::string camera_right = "camera_right_optical";
};

ros::Time toStamp(double t_sim, double epoch);

/// sensor_msgs/Imu; orientation_covariance[0] = -1 (no orientation); rate covariances from
/// the discrete white-noise sigmas [rad/s], [m/s^2].
sensor_msgs::Imu toImuMsg(const core::ImuSample& s, double epoch, const std::string& frame, double gyro_sigma,
                          double accel_sigma);

/// PointCloud2 with fields x y z intensity (float32, offsets 0 4 8 12), ring (uint16, 16),
/// time (float32 seconds after header.stamp, 20); point_step 24; header.stamp = sweep start.
sensor_msgs::PointCloud2 toPointCloud2(const core::sim::LidarScan& scan, double epoch, const std::string& frame);
/// The inverse (for tests and tools): reads x y z intensity ring time by field name.
core::sim::LidarScan fromPointCloud2(const sensor_msgs::PointCloud2& msg, double epoch);

/// mono8 for CV_8UC1, 32FC1 for CV_32FC1 (metres); throws std::invalid_argument otherwise.
sensor_msgs::Image toImageMsg(const cv::Mat& image, const ros::Time& stamp, const std::string& frame);

/// Rectified pinhole camera_info (plumb_bob, zero distortion). For the right camera of a
/// stereo pair P[3] = -fx * baseline.
sensor_msgs::CameraInfo toCameraInfo(const core::sim::CameraIntrinsics& K, const ros::Time& stamp,
                                     const std::string& frame, bool right);

/// Wheel odometry: pose in odom, twist in base_link, with the simulator's covariances.
nav_msgs::Odometry toOdometryMsg(const core::sim::WheelOdom& w, double epoch, const SimFrames& frames);

/// Ground truth: pose of base_link in map, twist (body frame) from the world velocity.
nav_msgs::Odometry toGroundTruthMsg(const core::NavState& s, double epoch, const SimFrames& frames);

/// Static transforms base_link -> imu_link, lidar_link, camera_left_optical, camera_right_optical.
tf2_msgs::TFMessage toStaticTf(const core::sim::SensorRig& rig, const ros::Time& stamp, const SimFrames& frames);

}  // namespace sim_conversions
}  // namespace dynamic_fusion_slam
