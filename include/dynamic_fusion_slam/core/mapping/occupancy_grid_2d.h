/**
 * @file occupancy_grid_2d.h
 * @brief 2D occupancy grid (MRPT mrpt::maps::COccupancyGridMap2D) from the 3D returns in a
 * height slice above the floor.
 *
 * Per sweep, the returns whose map-frame height lies in [floor_z + slice_min, floor_z +
 * slice_max] are binned by azimuth around the sensor origin (angular_bins over 360 degrees);
 * the nearest horizontal range per bin forms a planar 360-degree range scan that the grid
 * inserts with its own ray casting (free cells along each beam, an occupied cell at its end;
 * Bayesian update bounded by update_certainty). Empty bins are left untouched. The grid grows
 * to cover the sensor origin +- max_range.
 * Frames: map (REP-105); the grid lies in the map's x-y plane. Units: metres.
 */
#pragma once

#include "dynamic_fusion_slam/core/mapping/map_scan.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

/// Options of OccupancyGrid2D.
struct OccupancyGrid2DOptions {
  double resolution = 0.1;   ///< cell edge [m]
  double x_min = -10.0, x_max = 10.0, y_min = -10.0, y_max = 10.0;  ///< initial extent [m]
  double floor_z = 0.0;      ///< floor height in the map frame [m]
  double slice_min = 0.2;    ///< [m] above the floor: lowest return used
  double slice_max = 1.8;    ///< [m] above the floor: highest return used
  double min_range = 0.3;    ///< [m] horizontal; closer returns are ignored
  double max_range = 20.0;   ///< [m] horizontal; farther returns are ignored
  int angular_bins = 1440;   ///< beams of the planar scan over 360 degrees
  double update_certainty = 0.65;  ///< per-beam update probability, in (0.5, 1)

  /// Empty when valid, else every problem found.
  std::string validate() const;
};

/// What one insertion did.
struct GridInsertStats {
  bool inserted = false;     ///< false: no return in the slice (or invalid origin)
  std::size_t slice_points = 0;  ///< returns inside the height slice and range gates
  std::size_t valid_beams = 0;   ///< bins with a return
};

/**
 * The grid as a plain array, ready for nav_msgs/OccupancyGrid: row-major, row 0 at y =
 * origin_y, column 0 at x = origin_x (the lower-left corner of cell (0, 0)); values -1
 * unknown, else the occupancy probability in percent 0..100.
 */
struct OccupancyArray {
  int width = 0, height = 0;   ///< cells along x, y
  double resolution = 0.0;     ///< [m]
  double origin_x = 0.0, origin_y = 0.0;  ///< [m] map frame
  std::vector<std::int8_t> data;
};

/// The 2D occupancy grid.
class OccupancyGrid2D {
 public:
  /// @throws std::invalid_argument when @p options do not validate.
  explicit OccupancyGrid2D(const OccupancyGrid2DOptions& options = OccupancyGrid2DOptions());
  ~OccupancyGrid2D();
  OccupancyGrid2D(const OccupancyGrid2D&) = delete;
  OccupancyGrid2D& operator=(const OccupancyGrid2D&) = delete;

  /// Inserts the slice of one sweep (map frame). Nothing usable: the grid untouched.
  GridInsertStats insert(const MapScan& scan);

  /// -1 unknown (or outside the grid), else the occupancy [%] of the cell containing (x, y).
  int occupancyAt(double x, double y) const;
  OccupancyArray toArray() const;
  /// Writes the grid as an image (MRPT saveAsBitmapFile; format from the extension, e.g. .png);
  /// "" on success, else why.
  std::string savePng(const std::string& path) const;

  std::size_t scansInserted() const { return scans_; }
  void clear();
  const OccupancyGrid2DOptions& options() const { return options_; }

 private:
  struct Impl;  ///< holds the MRPT grid (MRPT headers stay out of this header)
  OccupancyGrid2DOptions options_;
  std::unique_ptr<Impl> impl_;
  std::size_t scans_ = 0;
};

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
