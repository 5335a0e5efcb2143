/**
 * @file sim_lidar.h
 * @brief The LiDAR front-end configured for the simulator's LiDAR: the sweep type converted
 * (same fields as the bag's /points_raw) and the preprocessing options matched to the
 * scenario's rings, vertical field of view, ranges and rate.
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"
#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/sim_types.h"

namespace dynamic_fusion_slam {
namespace core {

/// A simulated sweep as the front-end's input (LiDAR frame; ring and time present).
/// @param epoch [s] added to the stamp (as `simulate` does for bags).
lidar::LidarSweep sweepFromSim(const sim::LidarScan& scan, double epoch = 0.0);

/// @p base with the preprocessing matched to @p lidar (rings, FOV, ranges, sweep period and
/// the simulator's counter-clockwise rotation).
lidar::LidarOdometryOptions simLidarOptions(const sim::LidarOptions& lidar,
                                            lidar::LidarOdometryOptions base = {});

}  // namespace core
}  // namespace dynamic_fusion_slam
