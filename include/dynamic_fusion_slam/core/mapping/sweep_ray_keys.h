/**
 * @file sweep_ray_keys.h
 * @brief The unique voxels one sweep clears and marks, as OcTree keys sorted for BatchOcTree.
 *
 * The same sets as octomap's OccupancyOcTreeBase::computeDiscreteUpdate / computeUpdate
 * (no bounding box): occupied = the voxels of the returns within max_range; free = every
 * voxel a ray crosses from the origin up to (not including) its end voxel, minus the
 * occupied ones; a return beyond max_range casts its ray to max_range and marks nothing.
 * With discretize, one ray goes to the centre of each distinct end voxel (octomap's
 * discretize); without, one ray per return. Rays are octomap's computeRayKeys.
 *
 * Duplicates (end voxels with discretize, then ray voxels) are removed with a bit set over
 * the sweep's key bounding box (origin and returns), reused between sweeps; a box too large
 * for it (a huge max_range over resolution) falls back to a hash set. The result is radix
 * sorted (sortUpdates). Frames: map. Units: metres.
 */
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

/// What SweepRayKeys::compute found.
struct SweepKeyCounts {
  std::size_t rays = 0;          ///< rays cast
  std::size_t ray_steps = 0;     ///< voxels visited by the rays (with repeats)
  std::size_t occupied = 0;      ///< unique occupied voxels
  std::size_t free = 0;          ///< unique free voxels (not occupied)
  std::size_t outside = 0;       ///< returns or rays outside the tree's key range (dropped)
  bool hash_fallback = false;    ///< the bounding box was too large for the bit set
};

/// Computes a sweep's unique free and occupied keys (owns reusable buffers; not thread-safe).
class SweepRayKeys {
 public:
  /// Largest bit set, in voxels, before the hash-set fallback (2^28 bits = 32 MB).
  static constexpr std::uint64_t kMaxBitSetVoxels = 1ull << 28;

  /// @p max_bitset_voxels below kMaxBitSetVoxels forces the fallback (for tests).
  explicit SweepRayKeys(std::uint64_t max_bitset_voxels = kMaxBitSetVoxels)
      : max_bitset_voxels_(max_bitset_voxels) {}

  /**
   * Fills @p updates (cleared first) with encodeUpdate values of the sweep's occupied
   * (hit) and free (miss) voxels, sorted, each key once.
   * @param tree gives resolution and the key conversion; it is not modified
   * @param origin sensor origin, map frame [m]
   * @param points returns, map frame [m] (finite)
   * @param max_range [m] see the file comment; <= 0: unlimited
   */
  SweepKeyCounts compute(const octomap::OcTree& tree, const Eigen::Vector3f& origin,
                         const std::vector<Eigen::Vector3f>& points, double max_range, bool discretize,
                         std::vector<std::uint64_t>* updates);

 private:
  std::uint64_t max_bitset_voxels_;
  octomap::KeyRay ray_;
  std::vector<octomap::point3d> ends_;   ///< ray ends (end voxel centres with discretize)
  std::vector<char> end_hit_;            ///< per end: 1 marks its voxel, 0 is a max-range ray
  std::vector<octomap::OcTreeKey> end_keys_;
  std::vector<octomap::OcTreeKey> point_keys_;  ///< keys of the returns inside the tree
  std::vector<std::size_t> point_index_;        ///< their indices in the input
  std::vector<std::uint64_t> scratch_;   ///< radix sort buffer
  std::vector<std::uint64_t> bits_;      ///< seen voxels of the current bounding box
};

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
