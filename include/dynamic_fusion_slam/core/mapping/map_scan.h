/**
 * @file map_scan.h
 * @brief One sweep expressed in the map frame, the common input of every map builder
 * (OctoMap, MRPT point map, 2D occupancy grid).
 *
 * Frames: the points of a sweep arrive in the sensor frame; T_map_sensor maps them into the
 * map frame (REP-105 `map`, the fused pose). A MapScan holds the finite points in the map
 * frame and the sensor origin [m] every ray starts from. Units: metres, seconds.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

/// A sweep in the map frame.
struct MapScan {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< sensor origin in the map frame [m]
  std::vector<Eigen::Vector3f> points;               ///< finite points, map frame [m]
  std::size_t input_points = 0;  ///< points handed in (finite or not)
  std::size_t non_finite = 0;    ///< points dropped for a NaN/Inf coordinate
  bool valid() const { return origin.allFinite() && !points.empty(); }
};

/**
 * Rigid transform of a sweep: p_map = T_map_sensor * p_sensor; NaN/Inf points are dropped and
 * counted. A non-finite pose gives an empty scan (every point counted as non-finite).
 */
MapScan makeMapScan(const std::vector<Eigen::Vector3f>& points_sensor, const Pose3& T_map_sensor);

/**
 * Motion-compensated transform: point i, measured @p times[i] seconds after the sweep start,
 * is mapped with the pose interpolated (linear translation, slerp rotation) between
 * @p T_map_sensor_start (time 0) and @p T_map_sensor_end (time @p duration); times outside
 * [0, duration] are clamped. The ray origin is the sensor position at mid-sweep. When
 * @p times does not match @p points_sensor in size, or @p duration <= 0, the start pose is
 * used for every point (as makeMapScan).
 */
MapScan makeDeskewedMapScan(const std::vector<Eigen::Vector3f>& points_sensor,
                            const std::vector<float>& times, const Pose3& T_map_sensor_start,
                            const Pose3& T_map_sensor_end, double duration);

/// Pose at fraction @p s in [0, 1] between @p a and @p b (linear translation, slerp rotation).
Pose3 interpolatePose(const Pose3& a, const Pose3& b, double s);

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
