/**
 * @file fusion_parameters.h
 * @brief The fusion nodelet's static parameters (topics are remapped, frames and the
 * estimator are rosparams), loaded and validated in one place.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"
#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"

#include <dynamic_fusion_slam/FusionConfig.h>

#include <ros/node_handle.h>

#include <string>

namespace dynamic_fusion_slam {

struct FusionNodeletOptions {
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  core::EstimatorOptions estimator;           ///< which estimator runs, and its options
  std::string odom_sensor_id = "wheel_odom";  ///< sensor id given to odom_in
  bool use_odom_in = true;
  bool publish_tf = true;
  double status_rate = 10.0;                  ///< [Hz] sensor_weights / sensor_health
  int path_max_poses = 20000;
  double path_min_spacing = 0.05;             ///< [m] between poses kept on `path`
  std::string trajectory_file = "/tmp/dynamic_fusion_slam_trajectory.tum";
};

/**
 * Reads every parameter from @p pnh; returns an empty string when valid, else what is wrong.
 * Sliding-window parameters (the adaptive ones come from dynamic_reconfigure, see
 * adaptiveFromConfig): imu_gyro_noise_density [rad/s/sqrt(Hz)], imu_accel_noise_density
 * [m/s^2/sqrt(Hz)], imu_gyro_random_walk, imu_accel_random_walk, use_imu, fused_sensors
 * (list of sensor ids, empty: all), chain_span [s], chain_max_step [s], chain_max_degeneracy,
 * chain_lidar_drift and chain_visual_drift [m per m travelled], chain_lidar_drift_rotation
 * [rad per m], chain_lidar_drift_per_sigma and chain_lidar_drift_rotation_per_sigma [1/m],
 * chain_frames (bool) and
 * chain_frame_anchor_scale (measurement_chain.h), init_samples.
 */
std::string loadFusionOptions(const ros::NodeHandle& pnh, FusionNodeletOptions& out);

/// The cfg/Fusion.cfg values as the core's options (same names), clamped into their ranges.
core::AdaptiveFusionOptions adaptiveFromConfig(const dynamic_fusion_slam::FusionConfig& c);

}  // namespace dynamic_fusion_slam
