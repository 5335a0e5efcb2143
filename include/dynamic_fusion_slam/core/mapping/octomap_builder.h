/**
 * @file octomap_builder.h
 * @brief 3D occupancy (OctoMap OcTree) built from sweeps in the map frame by ray casting.
 *
 * Each sweep's rays run from the sensor origin to every return: every voxel crossed becomes
 * freer (prob_miss) once per sweep, every end voxel more occupied (prob_hit) once per sweep,
 * both clamped; a voxel both crossed and hit in one sweep is only hit. Returns closer than
 * min_range (the robot itself) are ignored; returns beyond max_range clear free space up to
 * max_range but mark nothing occupied. With discretize, one ray per distinct end voxel, cast
 * to its centre. These are the semantics of octomap::OcTree::insertPointCloud.
 *
 * Two implementations of them: batch_insertion (default) collects the sweep's unique keys in
 * a bit set (SweepRayKeys) and applies them in one depth-first pass over the tree
 * (BatchOcTree); it gives the same tree as insertPointCloud (non-lazy), at a fraction of the
 * CPU (bench_mapping). batch_insertion false calls insertPointCloud itself (the reference,
 * where discretize and lazy_eval are octomap's own).
 * Frames: map (REP-105). Units: metres.
 */
#pragma once

#include "dynamic_fusion_slam/core/mapping/map_scan.h"
#include "dynamic_fusion_slam/core/types.h"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

class BatchOcTree;
class SweepRayKeys;

/// Options of OctomapBuilder.
struct OctomapOptions {
  double resolution = 0.1;        ///< leaf voxel edge [m]
  double min_range = 0.3;         ///< [m] returns closer to the sensor are ignored
  double max_range = 30.0;        ///< [m] rays are truncated here (no occupied end voxel)
  double prob_hit = 0.7;          ///< occupancy probability of a hit, in (0.5, 1)
  double prob_miss = 0.4;         ///< occupancy probability of a traversal, in (0, 0.5)
  double clamping_min = 0.12;     ///< lower clamping probability, in (0, prob_miss)
  double clamping_max = 0.97;     ///< upper clamping probability, in (prob_hit, 1)
  double occupancy_threshold = 0.5;  ///< a voxel above this probability is occupied
  bool discretize = true;         ///< one ray per end voxel (octomap's discretize; faster)
  /// Own key collection and one tree pass per sweep (same map as octomap's insertPointCloud,
  /// faster); false: octomap::OcTree::insertPointCloud.
  bool batch_insertion = true;
  /// Only with batch_insertion false: octomap's lazy_eval, inner nodes updated (and the tree
  /// pruned) once per sweep instead of per key (slower here, see bench_mapping).
  bool lazy_eval = false;
  /// Height filter (map frame z): when on, returns outside [min_z, max_z] are dropped before
  /// insertion (e.g. to keep the floor or the ceiling out of the map). Off by default.
  bool height_filter = false;
  double min_z = -1.0;            ///< [m] map frame
  double max_z = 3.0;             ///< [m] map frame

  /// Empty when valid, else every problem found.
  std::string validate() const;
};

/// What one insertion did.
struct OctomapInsertStats {
  bool inserted = false;          ///< false: nothing usable in the scan (or invalid origin)
  std::size_t used = 0;           ///< returns cast as rays
  std::size_t non_finite = 0;     ///< dropped by makeMapScan for NaN/Inf
  std::size_t too_close = 0;      ///< closer than min_range
  std::size_t height_filtered = 0;  ///< outside [min_z, max_z] (height_filter on)
  std::size_t free_voxels = 0;      ///< batch_insertion: unique voxels cleared
  std::size_t occupied_voxels = 0;  ///< batch_insertion: unique voxels marked
};

/// An occupied leaf.
struct OccupiedVoxel {
  Eigen::Vector3f center;   ///< voxel centre, map frame [m]
  float size = 0.f;         ///< edge length [m] (>= resolution for pruned leaves)
  float probability = 0.f;  ///< occupancy probability
};

/// Occupancy of a point's voxel.
enum class VoxelState { Unknown, Free, Occupied };

/// The 3D occupancy map (owns an octomap::OcTree).
class OctomapBuilder {
 public:
  /// @throws std::invalid_argument when @p options do not validate.
  explicit OctomapBuilder(const OctomapOptions& options = OctomapOptions());
  ~OctomapBuilder();
  OctomapBuilder(const OctomapBuilder&) = delete;
  OctomapBuilder& operator=(const OctomapBuilder&) = delete;

  /// Ray-casts one sweep given in the map frame. Non-finite origin or no usable point:
  /// nothing inserted (stats.inserted false), the map untouched.
  OctomapInsertStats insert(const MapScan& scan);
  /// Convenience: points in the sensor frame and the sensor pose T_map_sensor.
  OctomapInsertStats insert(const std::vector<Eigen::Vector3f>& points_sensor,
                            const Pose3& T_map_sensor);

  /// Occupied leaves (probability above occupancy_threshold).
  std::vector<OccupiedVoxel> occupiedVoxels() const;
  /// State of the voxel containing @p p_map.
  VoxelState query(const Eigen::Vector3d& p_map) const;
  /// Axis-aligned box of the occupied voxels (their outer faces); false when none.
  bool occupiedBoundingBox(Eigen::Vector3d* min, Eigen::Vector3d* max) const;

  std::size_t leafCount() const;      ///< all leaves (free and occupied)
  std::size_t occupiedCount() const;  ///< occupied leaves
  std::size_t freeCount() const;      ///< free leaves
  std::size_t memoryBytes() const;    ///< OcTree memory usage
  std::size_t scansInserted() const { return scans_; }

  /// Prunes, then writes the maximum-likelihood binary tree (.bt); "" on success, else why.
  std::string writeBinary(const std::string& path);
  /// Prunes, then writes the full-probability tree (.ot); "" on success, else why.
  std::string writeFull(const std::string& path);

  void clear();
  const OctomapOptions& options() const { return options_; }
  const octomap::OcTree& tree() const;

 private:
  OctomapOptions options_;
  std::unique_ptr<BatchOcTree> tree_;
  std::unique_ptr<SweepRayKeys> keys_;      ///< batch_insertion's reusable buffers
  std::vector<Eigen::Vector3f> used_;       ///< the sweep's returns that pass the filters
  std::vector<std::uint64_t> updates_;      ///< batch_insertion: the sweep's sorted updates
  std::size_t scans_ = 0;
};

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
