/**
 * @file mapper.h
 * @brief The three maps fed together: OctoMap 3D occupancy, MRPT point map and 2D occupancy
 * grid, with the input checks (stamps strictly increasing, finite pose, usable points), the
 * decimation (every N-th accepted sweep is inserted) and saving all four files under one
 * prefix. This is what the ROS MapNodelet owns.
 * Frames: map (REP-105). Units: metres, seconds.
 */
#pragma once

#include "dynamic_fusion_slam/core/mapping/map_scan.h"
#include "dynamic_fusion_slam/core/mapping/occupancy_grid_2d.h"
#include "dynamic_fusion_slam/core/mapping/octomap_builder.h"
#include "dynamic_fusion_slam/core/mapping/point_map.h"

#include <cstddef>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

/// Options of Mapper (the three maps' options and the decimation).
struct MapperOptions {
  OctomapOptions octomap;
  PointMapOptions points;
  OccupancyGrid2DOptions grid;
  int insert_every_n = 2;  ///< insert the 1st, (1+N)th, ... accepted sweep; 1: all

  /// Empty when valid, else every problem found (prefixed by the map concerned).
  std::string validate() const;
};

/// What Mapper::insert did with one sweep.
struct MapperInsertResult {
  bool accepted = false;   ///< passed the checks (counted for the decimation)
  bool inserted = false;   ///< went into the maps (accepted and its turn)
  std::string drop_key;    ///< when not accepted: timestamp_invalid, timestamp_duplicate,
                           ///< timestamp_backwards, non_finite_pose, empty, all_nan
  std::string reason;      ///< human-readable
  OctomapInsertStats octomap;
  PointMapInsertStats points;
  GridInsertStats grid;
  double insert_ms = 0.0;  ///< wall time of the three insertions [ms]
};

/// Result of Mapper::save.
struct MapSaveResult {
  bool success = false;
  std::string message;
  std::vector<std::string> files;  ///< the files written
};

class Mapper {
 public:
  /// @throws std::invalid_argument when @p options do not validate.
  explicit Mapper(const MapperOptions& options = MapperOptions());

  /// One sweep at time @p stamp [s]: checked, decimated, inserted into the three maps.
  MapperInsertResult insert(double stamp, const MapScan& scan);

  /**
   * Writes <prefix>.bt, <prefix>.ot (OctoMap), <prefix>_grid.png (2D grid) and
   * <prefix>_points.txt (point map). Every file is attempted; success only if all four were
   * written. The prefix's directory must exist.
   */
  MapSaveResult save(const std::string& prefix);

  const OctomapBuilder& octomap() const { return octomap_; }
  const PointMap& points() const { return points_; }
  const OccupancyGrid2D& grid() const { return grid_; }
  std::size_t accepted() const { return accepted_; }
  std::size_t inserted() const { return inserted_; }
  double lastStamp() const { return last_stamp_; }
  const MapperOptions& options() const { return options_; }

 private:
  MapperOptions options_;
  OctomapBuilder octomap_;
  PointMap points_;
  OccupancyGrid2D grid_;
  std::size_t accepted_ = 0, inserted_ = 0;
  double last_stamp_ = 0.0;
  bool have_stamp_ = false;
};

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
