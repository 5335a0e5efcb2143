/**
 * @file local_map.h
 * @brief The registration target: edge and planar feature clouds with kd-trees
 * (FeatureMap), and a sliding window of keyframes that feeds it (LocalMap).
 *
 * Choice: PCL clouds indexed by a nanoflann kd-tree built directly over the pcl::PointCloud,
 * rather than MRPT point maps (mrpt::maps::CSimplePointsMap) or pcl::KdTreeFLANN:
 *  - the whole front-end already works on pcl::PointCloud (voxel filter, the registered scan
 *    and the local map go out as PointCloud2 via pcl_conversions without a copy per field);
 *    an MRPT map would need a copy into its own SoA float vectors on every rebuild;
 *  - CSimplePointsMap builds its (nanoflann) index lazily inside const queries (a mutable
 *    cache: a hidden write, not safe for concurrent readers, rebuilt after any insert); here
 *    the index is built once in build() and queries are truly const;
 *  - pcl::KdTreeFLANN (FLANN) opens an OpenMP parallel region for every single query; with
 *    ~10^4 queries per sweep that overhead was measurable (perf: libgomp + futex ~7 %), so
 *    the same nanoflann that MRPT uses (header-only, libnanoflann-dev) is used directly;
 *  - the map is rebuilt from the window anyway (bounded memory, no incremental insert needed),
 *    so MRPT's insertion-oriented features (insertion options, likelihood models) are unused.
 * Frames: the map is in the local odometry frame ("odom"); keyframe poses are T_odom_lidar.
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_types.h"
#include "dynamic_fusion_slam/core/types.h"

#include <deque>
#include <memory>
#include <string>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// Edge and planar clouds of a target with their kd-trees (immutable once built).
class FeatureMap {
 public:
  FeatureMap();
  ~FeatureMap();
  FeatureMap(const FeatureMap&) = delete;
  FeatureMap& operator=(const FeatureMap&) = delete;
  /// Builds the trees over @p edges and @p planes (copied by pointer; not modified later).
  void build(Cloud::ConstPtr edges, Cloud::ConstPtr planes);
  bool empty() const { return planes_->empty() && edges_->empty(); }
  const Cloud& edges() const { return *edges_; }
  const Cloud& planes() const { return *planes_; }
  Cloud::ConstPtr edgesPtr() const { return edges_; }
  Cloud::ConstPtr planesPtr() const { return planes_; }
  /// k nearest edge / planar points of @p p; returns the number found.
  int nearestEdges(const PointT& p, int k, std::vector<int>* idx, std::vector<float>* d2) const;
  int nearestPlanes(const PointT& p, int k, std::vector<int>* idx, std::vector<float>* d2) const;

 private:
  struct Index;  // nanoflann tree over one cloud (defined in local_map.cpp)
  Cloud::ConstPtr edges_, planes_;
  std::unique_ptr<Index> edge_index_, plane_index_;
};

/// Tunables of the sliding-window map.
struct LocalMapOptions {
  double keyframe_distance = 1.0;   ///< [m] new keyframe after this translation
  double keyframe_angle_deg = 10.0; ///< [deg] or after this rotation
  int max_keyframes = 12;           ///< window length (bounds memory)
  double edge_voxel = 0.2;          ///< [m] voxel of the edge map
  double plane_voxel = 0.4;         ///< [m] voxel of the planar map
  std::size_t max_points = 150000;  ///< hard cap on map points (edges + planes)
  std::string validate() const;     ///< empty when valid
};

/// Sliding window of keyframes (features in the odom frame) and the FeatureMap built from it.
class LocalMap {
 public:
  explicit LocalMap(const LocalMapOptions& opt = LocalMapOptions());
  void setOptions(const LocalMapOptions& opt) { opt_ = opt; }
  void reset();
  bool empty() const { return keyframes_.empty(); }
  std::size_t keyframeCount() const { return keyframes_.size(); }
  /// True when @p T_odom_lidar is far enough from the last keyframe (or there is none).
  bool needsKeyframe(const Pose3& T_odom_lidar) const;
  /**
   * Adds the dense feature sets of @p body (LiDAR frame; map_edges/map_planes, or
   * edges/planes when those are empty) seen at @p T_odom_lidar, voxelised, drops the oldest
   * keyframe beyond max_keyframes and rebuilds the map. Non-finite poses or points and sets
   * without planar points are refused (false) and leave the map unchanged.
   */
  bool addKeyframe(const Pose3& T_odom_lidar, const FeatureSet& body);
  const FeatureMap& map() const { return *map_; }
  /// The current map clouds in the odom frame (for visualisation; shared, do not modify).
  Cloud::ConstPtr edgeCloud() const { return map_->edgesPtr(); }
  Cloud::ConstPtr planeCloud() const { return map_->planesPtr(); }

 private:
  struct Keyframe {
    Pose3 T_odom_lidar;
    Cloud::Ptr edges, planes;  // odom frame
  };
  void rebuild();
  LocalMapOptions opt_;
  std::deque<Keyframe> keyframes_;
  std::shared_ptr<FeatureMap> map_;
};

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
