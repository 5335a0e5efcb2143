/**
 * @file sim_types.h
 * @brief Value types produced by the multi-sensor simulator (ROS-free).
 *
 * Frames: world (= map, z up, REP-103), base (= base_link, x forward, y left, z up),
 * imu, lidar (x forward, z up, like a Velodyne), camera optical frames (z forward, x right,
 * y down, REP-103 "_optical"). Poses are T_a_b (maps points from b into a). Times in seconds
 * of simulation time (0 = scenario start).
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

/// Exact kinematic state of the base frame at one instant.
struct TrajectoryState {
  double t = 0.0;                           ///< [s]
  Pose3 T_world_base = Pose3::Identity();   ///< pose of base in world
  Vec3 velocity = Vec3::Zero();             ///< base origin velocity in world [m/s]
  Vec3 acceleration = Vec3::Zero();         ///< base origin acceleration in world [m/s^2]
  Vec3 angular_velocity = Vec3::Zero();     ///< body rate in base frame [rad/s]
  Vec3 angular_acceleration = Vec3::Zero(); ///< d/dt of angular_velocity, base frame [rad/s^2]
};

/// Pinhole intrinsics of the (rectified) camera; the right camera of a stereo pair has the
/// same intrinsics and sits `baseline` metres along +x of the left optical frame.
struct CameraIntrinsics {
  double fx = 400.0;   ///< [px]
  double fy = 400.0;   ///< [px]
  double cx = 319.5;   ///< [px]
  double cy = 239.5;   ///< [px]
  int width = 640;     ///< [px]
  int height = 480;    ///< [px]
  double baseline = 0.12;  ///< stereo baseline [m] (0 for a mono / RGB-D camera)
};

/// Sensor extrinsics, all relative to base_link.
struct SensorRig {
  Pose3 T_base_imu = Pose3::Identity();
  Pose3 T_base_lidar = Pose3::Identity();
  Pose3 T_base_camera = Pose3::Identity();  ///< left (or RGB-D) camera optical frame
  CameraIntrinsics camera;
  /// Right camera optical frame: T_base_camera * translation(+baseline, 0, 0).
  Pose3 T_base_camera_right() const {
    Pose3 T = Pose3::Identity();
    T.translation() = Vec3(camera.baseline, 0.0, 0.0);
    return T_base_camera * T;
  }
};

/// One LiDAR return, in the LiDAR frame at its own firing time `time` (no deskew, like a raw driver).
struct LidarPoint {
  float x = 0.f, y = 0.f, z = 0.f;  ///< [m]
  float intensity = 0.f;            ///< [0, 255]
  std::uint16_t ring = 0;           ///< 0 = lowest elevation
  float time = 0.f;                 ///< [s] after the scan stamp (sweep start)
};

/// One full 360-degree sweep.
struct LidarScan {
  double stamp = 0.0;            ///< sweep start [s] (shifted by a time_offset fault)
  double sweep_duration = 0.1;   ///< [s]
  std::vector<LidarPoint> points;
};

/// A rectified stereo pair.
struct StereoFrame {
  double stamp = 0.0;   ///< exposure time [s]
  cv::Mat left;         ///< CV_8UC1
  cv::Mat right;        ///< CV_8UC1
  cv::Mat left_depth;   ///< CV_32FC1 true optical-axis depth of the left image [m], NaN: none
};

/// An RGB-D (here grey + depth) frame, depth registered to the image.
struct RgbdFrame {
  double stamp = 0.0;
  cv::Mat image;  ///< CV_8UC1
  cv::Mat depth;  ///< CV_32FC1, optical-axis depth [m], NaN where there is no return
};

/// Wheel odometry: body twist plus its dead-reckoned planar integral in the odom frame.
struct WheelOdom {
  double stamp = 0.0;
  Vec3 linear_velocity = Vec3::Zero();   ///< base frame [m/s]
  Vec3 angular_velocity = Vec3::Zero();  ///< base frame [rad/s]
  Pose3 T_odom_base = Pose3::Identity(); ///< integrated pose (starts at identity)
  Mat6 pose_covariance = Mat6::Identity();
  Mat6 twist_covariance = Mat6::Identity();
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
