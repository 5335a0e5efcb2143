/**
 * @file preprocessing.h
 * @brief Sweep hygiene and organisation: drop NaN/Inf and out-of-range points, recover the
 * ring from the elevation angle and the time from the azimuth when the driver gave neither,
 * sort each ring along the scan direction, and voxel-downsample clouds.
 *
 * Frames: the LiDAR frame (x forward, y left, z up). Units: metres, seconds, degrees where the
 * option name says so.
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_types.h"

#include <cstdint>
#include <string>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// Tunables of the preprocessing stage.
struct PreprocessOptions {
  double min_range = 0.5;            ///< [m] closer returns are dropped (robot body, range 0)
  double max_range = 120.0;          ///< [m] farther returns are dropped (absurd ranges)
  int num_rings = 16;                ///< number of lasers (used to recover rings from elevation)
  double vertical_fov_min_deg = -15.0;  ///< [deg] elevation of the lowest laser
  double vertical_fov_max_deg = 15.0;   ///< [deg] elevation of the highest laser
  double sweep_period = 0.1;         ///< [s] one revolution (used to recover times from azimuth)
  double max_sweep_duration = 0.25;  ///< [s] per-point times outside [0, this] are not trusted
  bool clockwise = true;             ///< rotation seen from above (Velodyne/Ouster: clockwise)
  std::string validate() const;      ///< empty when valid, otherwise what is wrong
};

/// What preprocessing did to one sweep.
struct PreprocessStats {
  std::size_t input_points = 0;
  std::size_t non_finite = 0;     ///< NaN/Inf coordinates
  std::size_t out_of_range = 0;   ///< outside [min_range, max_range]
  std::size_t out_of_fov = 0;     ///< ring recovery: elevation outside the vertical FOV
  std::size_t bad_ring = 0;       ///< ring field >= num_rings
  std::size_t kept_points = 0;
  bool ring_recovered = false;    ///< rings came from the elevation angle
  bool time_recovered = false;    ///< times came from the azimuth angle
  std::string note;               ///< why a fallback was used (empty when none)
};

/// Ring index of a point from its elevation, or -1 when it is outside the FOV by more than
/// half a ring spacing. Assumes evenly spaced lasers between the FOV limits.
int ringFromElevation(double x, double y, double z, const PreprocessOptions& opt);

/// FNV-1a hash of a sweep's point data (every field of every point, in order; not the stamp):
/// equal for a sweep a frozen driver republished with a new stamp.
std::uint64_t sweepHash(const LidarSweep& sweep);

/**
 * Checks, filters and organises @p sweep into rings sorted by time. Per-point times that are
 * missing, non-finite, negative, beyond max_sweep_duration or all identical are replaced by
 * times from the azimuth (stats->time_recovered, stats->note say so). Never throws.
 * @return false with @p reason when nothing usable is left (empty, all NaN, all out of range).
 */
bool organizeSweep(const LidarSweep& sweep, const PreprocessOptions& opt, OrganizedScan* out,
                   PreprocessStats* stats, std::string* reason);

/// Flattens an organised scan into a PCL cloud (same frame).
Cloud::Ptr toCloud(const OrganizedScan& scan);

/**
 * Voxel-grid downsampling with a hash-free sort of voxel keys: each occupied voxel of size
 * @p leaf [m] yields the centroid of its points (intensity averaged). leaf <= 0 copies.
 * Points farther than ~1e5 voxels from the origin are dropped.
 */
Cloud::Ptr voxelDownsample(const Cloud& in, double leaf);

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
