/**
 * @file feature_extraction.h
 * @brief LOAM-style features: a curvature over the neighbours along each ring picks edge
 * points (sharp) and planar points (flat), spread evenly by splitting each ring into sectors,
 * with occluded points and points on surfaces hit at a grazing angle rejected.
 *
 * Curvature of point i with the 2k neighbours j = i-k..i+k along its ring:
 *   c_i = |sum_j (p_j - p_i)| / sum_j |p_j - p_i|   in [0, 1]
 * 0 on a straight (planar) run, ~0.7 at a right-angle corner; dimensionless, so it does not
 * depend on range or angular resolution (unlike LOAM's raw sum).
 * Frames: whatever frame the scan is in (after deskew: LiDAR frame at the sweep end).
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_types.h"

#include <string>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// Tunables of the feature extraction.
struct FeatureOptions {
  int half_window = 5;            ///< k: neighbours on each side used for the curvature
  int sectors_per_ring = 6;       ///< each ring is split into this many equal sectors
  int max_edges_per_sector = 4;   ///< sharpest points kept per sector
  int max_planes_per_sector = 12; ///< flattest points kept per sector
  double edge_threshold = 0.3;    ///< c above this: edge candidate
  double plane_threshold = 0.06;  ///< c below this: planar candidate
  double occlusion_ratio = 0.1;   ///< depth jump / range above this between neighbours: occlusion
  double gap_factor = 4.0;        ///< azimuth step > this x the ring's median step: scan gap
  double grazing_factor = 5.0;    ///< step on both sides > this x range x azimuth step: grazing
  double min_range = 0.5;         ///< [m] no features closer than this
  std::string validate() const;   ///< empty when valid
};

/// Counters of one extraction, for the quality figures and the tests.
struct FeatureStats {
  std::size_t candidates = 0;  ///< points with a full neighbourhood
  std::size_t occluded = 0;    ///< rejected next to a depth discontinuity or gap
  std::size_t grazing = 0;     ///< rejected as hit at a grazing angle (beam parallel to surface)
  std::size_t edges = 0;       ///< selected edges
  std::size_t planes = 0;      ///< selected planar points
};

/**
 * Extracts edge and planar points from an organised scan (rings sorted along the scan).
 * Output clouds are in the scan's frame. Never throws; an empty scan gives empty sets.
 */
FeatureSet extractFeatures(const OrganizedScan& scan, const FeatureOptions& opt,
                           FeatureStats* stats = nullptr);

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
