/**
 * @file octree_batch_update.h
 * @brief One sweep's voxel updates applied to an OcTree in a single depth-first pass.
 *
 * octomap::OcTree::updateNode walks from the root to the leaf twice per key (an early-abort
 * search, then the update) and refreshes every inner node on the path each time. Here the
 * sweep's updates are sorted by their Morton code (the octree's own child order), so the tree
 * is walked once: every touched inner node is visited once, pruned or refreshed once, after
 * all the updates below it. The result is the tree octomap's updateNode gives for the same set
 * of unique keys (non-lazy, no change detection): the same leaves, values and pruning.
 */
#pragma once

#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

/// Morton code of an OcTree key: bit 3*l + {0,1,2} is bit l of key {x,y,z}, so child index
/// at tree level l (0 = leaves) is (code >> 3*l) & 7, as octomap::computeChildIdx.
std::uint64_t mortonCode(const octomap::OcTreeKey& key);
/// Inverse of mortonCode.
octomap::OcTreeKey mortonKey(std::uint64_t code);

/// One voxel update: (mortonCode << 1) | hit. Sorting these sorts by Morton code.
inline std::uint64_t encodeUpdate(const octomap::OcTreeKey& key, bool hit) {
  return (mortonCode(key) << 1) | (hit ? 1u : 0u);
}

/// Sorts encodeUpdate values ascending (LSD radix sort over the bits that differ; a sweep's
/// keys share their high bits). @p scratch is a reusable buffer.
void sortUpdates(std::vector<std::uint64_t>* updates, std::vector<std::uint64_t>* scratch);

/// An OcTree that applies a sweep's updates in one pass (it only adds that method; it reads,
/// writes and iterates as octomap::OcTree).
class BatchOcTree : public octomap::OcTree {
 public:
  explicit BatchOcTree(double resolution) : octomap::OcTree(resolution) {}

  /**
   * Applies prob_hit (hit bit set) or prob_miss to each voxel of @p updates, which must be
   * encodeUpdate values sorted ascending with unique keys. Voxels already clamped in the
   * update's direction are left as they are (as updateNode's early abort).
   * @return the number of leaves whose value changed.
   */
  std::size_t applySorted(const std::vector<std::uint64_t>& updates);

 private:
  bool updateRecurs(octomap::OcTreeNode* node, bool just_created, const std::uint64_t* first,
                    const std::uint64_t* last, unsigned depth, std::size_t* changed);
  bool allNoOps(const octomap::OcTreeNode* node, const std::uint64_t* first,
                const std::uint64_t* last) const;
};

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
