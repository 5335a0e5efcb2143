/**
 * @file point_map.h
 * @brief Accumulated 3D point map (MRPT mrpt::maps::CSimplePointsMap), voxel-decimated.
 *
 * Every sweep's returns (map frame) within [min_range, max_range] of the sensor origin are
 * added unless a point already lies in the same cube of edge min_distance (a hash set of voxel
 * keys keeps the map at most one point per cube, so repeated sweeps of the same surface do not
 * grow it). Once max_points are stored, further points are refused and counted.
 * Frames: map (REP-105). Units: metres.
 */
#pragma once

#include "dynamic_fusion_slam/core/mapping/map_scan.h"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_set>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

/// Options of PointMap.
struct PointMapOptions {
  double min_distance = 0.1;     ///< [m] decimation cube edge (one point per cube)
  std::size_t max_points = 2000000;  ///< points stored at most
  double min_range = 0.3;        ///< [m] returns closer to the sensor are ignored
  double max_range = 30.0;       ///< [m] returns farther are ignored

  /// Empty when valid, else every problem found.
  std::string validate() const;
};

/// What one insertion did.
struct PointMapInsertStats {
  std::size_t added = 0;        ///< new points stored
  std::size_t duplicates = 0;   ///< their cube already had a point
  std::size_t out_of_range = 0; ///< outside [min_range, max_range] or beyond the key range
  std::size_t refused_full = 0; ///< refused because max_points was reached
  std::size_t non_finite = 0;   ///< NaN/Inf (from the MapScan and here)
};

/// The accumulated point map.
class PointMap {
 public:
  /// @throws std::invalid_argument when @p options do not validate.
  explicit PointMap(const PointMapOptions& options = PointMapOptions());
  ~PointMap();
  PointMap(const PointMap&) = delete;
  PointMap& operator=(const PointMap&) = delete;

  /// Adds one sweep (map frame). Invalid origin: nothing added.
  PointMapInsertStats insert(const MapScan& scan);

  std::size_t size() const;
  bool full() const { return size() >= options_.max_points; }
  /// The stored points (map frame) in insertion order.
  std::vector<Eigen::Vector3f> points() const;
  /// Writes "x y z" per line (CSimplePointsMap::save3D_to_text_file); "" on success.
  std::string saveText(const std::string& path) const;

  void clear();
  const PointMapOptions& options() const { return options_; }

 private:
  struct Impl;  ///< holds the MRPT map (MRPT headers stay out of this header)
  PointMapOptions options_;
  std::unique_ptr<Impl> impl_;
  std::unordered_set<std::uint64_t> voxels_;
};

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
