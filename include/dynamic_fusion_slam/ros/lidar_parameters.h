/**
 * @file lidar_parameters.h
 * @brief The LiDAR front-end nodelet's parameters, loaded and validated in one place: static
 * rosparams (frames, sensor id, ring count and vertical field of view, queue, IMU use,
 * diagnostics) and the dynamic_reconfigure tunables (cfg/Lidar.cfg) cleaned and copied into
 * the core options.
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"

#include <dynamic_fusion_slam/LidarConfig.h>
#include <ros/node_handle.h>

#include <string>

namespace dynamic_fusion_slam {

/// Static parameters of LidarFrontendNodelet (all in the private namespace).
struct LidarNodeletOptions {
  std::string base_frame = "base_link";  ///< body frame of the measurements (REP-105)
  /// LiDAR frame override; empty: the cloud header's frame_id (the TF lookup source).
  std::string lidar_frame;
  std::string sensor_id = "lidar";
  int num_rings = 16;                    ///< lasers (ring recovery when the cloud has no ring)
  double vertical_fov_min_deg = -15.0;   ///< [deg] elevation of the lowest laser
  double vertical_fov_max_deg = 15.0;    ///< [deg] elevation of the highest laser
  double sweep_period = 0.1;             ///< [s] one revolution (time recovery)
  bool clockwise = true;                 ///< rotation seen from above (Velodyne/Ouster: true)
  bool use_imu = true;                   ///< buffer imu/data for deskew and the rotation guess
  /// [s] of IMU kept, at least (the front-end's lidarImuBufferSeconds(), max_bridged_gap +
  /// max_time_gap, when longer: a dropout is bridged with the gyro over all of it)
  double imu_buffer = 1.0;
  int queue_size = 5;                    ///< points_raw subscriber queue [messages]
  double tf_timeout = 0.5;               ///< [s] wait for base <- lidar on /tf_static
  double max_absurd_share = 0.5;         ///< share of out-of-range returns above: sweep dropped
  double expected_rate = 10.0;           ///< sweep rate for the frequency diagnostics [Hz]
  double rate_tolerance = 0.3;           ///< accepted relative deviation from expected_rate
  double warn_throttle = 5.0;            ///< [s] between repeated warnings

  /// Empty when valid, else every problem found.
  std::string validate() const;
};

/// Reads every static parameter from @p pnh; empty string when valid, else what is wrong.
std::string loadLidarOptions(const ros::NodeHandle& pnh, LidarNodeletOptions& out);

/// The static parameters' part of the core options (sensor id, rings, FOV, sweep period).
void applyLidarStatic(const LidarNodeletOptions& in, core::lidar::LidarOdometryOptions& out);

/// Cleans a reconfigure request in place: min < max ranges, initial gates >= final gates,
/// plane < edge threshold, well ratio > degenerate ratio.
void cleanLidarConfig(dynamic_fusion_slam::LidarConfig& config);
/// Copies the (cleaned) tunables into the core options (the rest of @p out is kept).
void applyLidarConfig(const dynamic_fusion_slam::LidarConfig& config,
                      core::lidar::LidarOdometryOptions& out);

}  // namespace dynamic_fusion_slam
