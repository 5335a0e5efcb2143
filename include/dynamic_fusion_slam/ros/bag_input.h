/**
 * @file bag_input.h
 * @brief Reads a rosbag in time order and turns its messages into core inputs with the same
 * conversions the nodelets use: IMU samples rotated into the body frame (extrinsics from the
 * bag's /tf_static), odometry into relative measurements, front-end measurements as they are.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <functional>
#include <map>
#include <string>

namespace dynamic_fusion_slam {

struct BagInputOptions {
  std::string imu_topic = "/imu/data";
  std::string odom_topic = "/odom_in";
  std::string measurement_topic = "/measurements";
  std::string base_frame = "base_link";
  std::string odom_sensor_id = "wheel_odom";
  bool use_odom = true;
  double start = 0.0;      ///< seconds skipped from the bag's start
  double duration = -1.0;  ///< seconds read (-1: all)
};

/// Counters of what was read and what was dropped (by reason).
struct BagInputStats {
  long imu = 0;
  long odom = 0;
  long measurements = 0;
  std::map<std::string, long> dropped;
};

struct BagInputSinks {
  std::function<void(const core::ImuSample&)> imu;
  std::function<void(const core::SensorMeasurement&)> measurement;
};

/// Plays @p bag_path into the sinks; throws std::runtime_error when the bag cannot be read.
BagInputStats playBag(const std::string& bag_path, const BagInputOptions& options,
                      const BagInputSinks& sinks);

}  // namespace dynamic_fusion_slam
