/**
 * @file bag_input.h
 * @brief Reads a rosbag in time order and turns its messages into core inputs with the same
 * conversions the nodelets use: IMU samples rotated into the body frame (extrinsics from the
 * bag's /tf_static), odometry into relative measurements, front-end measurements as they are.
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_types.h"
#include "dynamic_fusion_slam/core/types.h"
#include "dynamic_fusion_slam/ros/visual_conversions.h"

#include <opencv2/core.hpp>

#include <functional>
#include <map>
#include <memory>
#include <string>

namespace dynamic_fusion_slam {

struct BagInputOptions {
  std::string imu_topic = "/imu/data";
  std::string odom_topic = "/odom_in";
  std::string measurement_topic = "/measurements";
  std::string base_frame = "base_link";
  std::string odom_sensor_id = "wheel_odom";
  bool use_odom = true;
  /// Visual input: "" (none), "stereo" or "rgbd". Images go to the stereo / rgbd sinks after
  /// visual_setup was called once with the camera model (first valid camera_info per topic).
  std::string visual;
  std::string stereo_left_topic = "/stereo/left/image_raw";
  std::string stereo_right_topic = "/stereo/right/image_raw";
  std::string stereo_left_info_topic = "/stereo/left/camera_info";
  std::string stereo_right_info_topic = "/stereo/right/camera_info";
  std::string rgbd_image_topic = "/rgbd/image";
  std::string rgbd_depth_topic = "/rgbd/depth";
  std::string rgbd_info_topic = "/rgbd/camera_info";
  /// LiDAR input: sweeps on lidar_topic go to the lidar sink after lidar_setup was called
  /// once with T_base_lidar (from /tf_static, frame of the first cloud).
  bool lidar = false;
  std::string lidar_topic = "/points_raw";
  double start = 0.0;      ///< seconds skipped from the bag's start
  double duration = -1.0;  ///< seconds read (-1: all)
};

/// Counters of what was read and what was dropped (by reason).
struct BagInputStats {
  long imu = 0;
  long odom = 0;
  long measurements = 0;
  long visual_frames = 0;  ///< stereo pairs / RGB-D frames handed to the sinks
  long lidar_sweeps = 0;   ///< clouds converted and handed to the lidar sink
  std::map<std::string, long> dropped;
};

struct BagInputSinks {
  std::function<void(const core::ImuSample&)> imu;
  std::function<void(const core::SensorMeasurement&)> measurement;
  /// Called once before the first image; returning false disables the visual input.
  std::function<bool(const VisualCameraSetup&)> visual_setup;
  /// A stereo pair of equal stamps (mono8 views, valid during the call) [s].
  std::function<void(double t_left, double t_right, const cv::Mat& left, const cv::Mat& right)>
      stereo;
  /// An RGB-D frame: mono8 image and depth (32FC1 m or 16UC1 mm) [s].
  std::function<void(double t, const cv::Mat& image, const cv::Mat& depth)> rgbd;
  /// Called once before the first sweep with T_base_lidar [m]; false disables the LiDAR input.
  std::function<bool(const core::Pose3& T_base_lidar)> lidar_setup;
  /// One sweep (LiDAR frame, stamp = sweep start), converted by conversions::sweepFromMsg.
  std::function<void(const core::lidar::LidarSweep&)> lidar;
};

/// Plays @p bag_path into the sinks; throws std::runtime_error when the bag cannot be read.
BagInputStats playBag(const std::string& bag_path, const BagInputOptions& options,
                      const BagInputSinks& sinks);

}  // namespace dynamic_fusion_slam
