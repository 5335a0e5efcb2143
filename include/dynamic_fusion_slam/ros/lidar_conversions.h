/**
 * @file lidar_conversions.h
 * @brief sensor_msgs/PointCloud2 <-> the LiDAR core's types, shared by the LiDAR front-end
 * nodelet and the offline bag input (the same field detection and checks in both).
 *
 * Field detection (by name, any order and offset, little-endian only):
 *  - x, y, z: FLOAT32 or FLOAT64, required;
 *  - intensity (or "reflectivity"): FLOAT32, FLOAT64, UINT8 or UINT16, optional;
 *  - ring (or "line"): UINT8, UINT16, INT16, INT32 or UINT32, optional;
 *  - per-point time, optional: "time" or "t_offset" FLOAT32/FLOAT64 [s] after header.stamp
 *    (Velodyne, our simulator), "t" UINT32 [ns] after header.stamp (Ouster), "timestamp"
 *    FLOAT64 absolute [s] (Hesai; made relative to header.stamp).
 * An optional field of an unexpected type is ignored (the core then recovers rings from the
 * elevation and times from the azimuth) and named in CloudFields::note. header.stamp is the
 * sweep START (the convention of the Velodyne/Ouster drivers and `simulate`).
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_types.h"

#include <sensor_msgs/PointCloud2.h>

#include <string>

namespace dynamic_fusion_slam {
namespace conversions {

/// What sweepFromMsg found in a cloud.
struct CloudFields {
  bool intensity = false;
  bool ring = false;
  bool time = false;
  std::string time_field;    ///< name of the time field used ("" when none)
  std::size_t points = 0;    ///< width * height
  std::size_t non_finite = 0;  ///< points with a NaN/Inf coordinate (kept; the core drops them)
  std::string note;          ///< optional fields ignored for their type
};

/**
 * Converts @p msg into @p out (LiDAR frame = msg.header.frame_id). Returns "" on success,
 * otherwise the reason, prefixed by its key: "missing_fields: ...", "field_type: ...",
 * "malformed: ..." (big-endian, point_step or data size inconsistent). An empty cloud converts
 * (0 points; the core refuses it).
 */
std::string sweepFromMsg(const sensor_msgs::PointCloud2& msg, core::lidar::LidarSweep* out,
                         CloudFields* fields = nullptr);

/// A sweep as PointCloud2 (x y z intensity FLOAT32, ring UINT16, time FLOAT32 [s], 24 bytes per
/// point; ring / time only when the sweep has them), stamp = sweep.stamp.
sensor_msgs::PointCloud2 sweepToMsg(const core::lidar::LidarSweep& sweep, const std::string& frame);

/// A PCL cloud (x y z intensity FLOAT32) for rviz outputs (registered scan, local map).
void cloudToMsg(const core::lidar::Cloud& cloud, sensor_msgs::PointCloud2* msg);

}  // namespace conversions
}  // namespace dynamic_fusion_slam
