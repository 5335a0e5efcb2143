/**
 * @file lidar_types.h
 * @brief ROS-free input and intermediate types of the LiDAR front-end.
 *
 * Frames: every point of a LidarSweep is in the LiDAR frame (x forward, y left, z up,
 * REP-103) at the instant it was measured. After deskewing, points are in the LiDAR frame at
 * the END of the sweep (see deskew.h). Units: metres, seconds, radians.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// One raw LiDAR return.
struct LidarPoint {
  float x = 0.f;          ///< [m], LiDAR frame at the measurement instant
  float y = 0.f;          ///< [m]
  float z = 0.f;          ///< [m]
  float intensity = 0.f;  ///< sensor units (not interpreted)
  std::uint16_t ring = 0; ///< laser index, 0 = lowest beam (valid only when has_ring)
  float time = 0.f;       ///< [s] offset from LidarSweep::stamp, >= 0 (valid only when has_time)
};

/// One full revolution of a spinning LiDAR.
struct LidarSweep {
  double stamp = 0.0;               ///< [s] time of the sweep START; point times are offsets from it
  std::vector<LidarPoint> points;   ///< in acquisition order or any order
  bool has_ring = false;            ///< false: rings are recovered from the elevation angle
  bool has_time = false;            ///< false: times are recovered from the azimuth angle
};

/// The point type used inside the front-end (PCL, so that kd-trees and filters apply).
using PointT = pcl::PointXYZI;
using Cloud = pcl::PointCloud<PointT>;

/// A point after preprocessing: position, ring, time offset and its index along its ring.
struct ScanPoint {
  float x = 0.f, y = 0.f, z = 0.f;  ///< [m]
  float intensity = 0.f;
  float range = 0.f;                ///< [m] distance from the sensor origin
  float time = 0.f;                 ///< [s] offset from the sweep stamp
  float azimuth = 0.f;              ///< [rad] atan2(y, x) at acquisition
  std::uint16_t ring = 0;
};

/**
 * A preprocessed sweep organised by rings: rings[r] holds the points of laser r sorted by
 * acquisition time (i.e. along the scan direction), which is what curvature needs.
 */
struct OrganizedScan {
  double stamp = 0.0;                       ///< [s] sweep start
  double duration = 0.0;                    ///< [s] max point time offset (sweep length)
  std::vector<std::vector<ScanPoint>> rings;
  std::size_t size() const {
    std::size_t n = 0;
    for (const auto& r : rings) n += r.size();
    return n;
  }
};

/**
 * Edge and planar features of one sweep, all in the same frame (LOAM's four sets): the
 * selected few (sharpest / flattest per sector) are registered; the dense sets (every point
 * above / below the thresholds) go into the map that later sweeps register against.
 */
struct FeatureSet {
  Cloud::Ptr edges{new Cloud};      ///< selected high-curvature points (point-to-line)
  Cloud::Ptr planes{new Cloud};     ///< selected low-curvature points (point-to-plane)
  Cloud::Ptr map_edges{new Cloud};  ///< all edge candidates ("less sharp"), for the map
  Cloud::Ptr map_planes{new Cloud}; ///< all planar candidates ("less flat"), for the map
};

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
