#include "dynamic_fusion_slam/core/mapping/octree_batch_update.h"

#include <algorithm>
#include <utility>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

namespace {

/// Spreads the 16 bits of @p v to every third bit (bit i -> bit 3i).
std::uint64_t spread3(std::uint64_t v) {
  v &= 0xffffull;
  v = (v | (v << 32)) & 0x1f00000000ffffull;
  v = (v | (v << 16)) & 0x1f0000ff0000ffull;
  v = (v | (v << 8)) & 0x100f00f00f00f00full;
  v = (v | (v << 4)) & 0x10c30c30c30c30c3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}

/// Inverse of spread3.
std::uint64_t compact3(std::uint64_t v) {
  v &= 0x1249249249249249ull;
  v = (v ^ (v >> 2)) & 0x10c30c30c30c30c3ull;
  v = (v ^ (v >> 4)) & 0x100f00f00f00f00full;
  v = (v ^ (v >> 8)) & 0x1f0000ff0000ffull;
  v = (v ^ (v >> 16)) & 0x1f00000000ffffull;
  v = (v ^ (v >> 32)) & 0xffffull;
  return v;
}

/// Child index of an encoded update at tree level @p level (0 = leaves).
unsigned childAt(std::uint64_t update, unsigned level) {
  return static_cast<unsigned>((update >> (3 * level + 1)) & 7u);
}

}  // namespace

std::uint64_t mortonCode(const octomap::OcTreeKey& key) {
  return spread3(key[0]) | (spread3(key[1]) << 1) | (spread3(key[2]) << 2);
}

octomap::OcTreeKey mortonKey(std::uint64_t code) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(compact3(code)),
                            static_cast<octomap::key_type>(compact3(code >> 1)),
                            static_cast<octomap::key_type>(compact3(code >> 2)));
}

void sortUpdates(std::vector<std::uint64_t>* updates, std::vector<std::uint64_t>* scratch) {
  std::vector<std::uint64_t>& v = *updates;
  if (v.size() < 2) return;
  std::uint64_t differ = 0;
  for (std::uint64_t u : v) differ |= u ^ v[0];
  constexpr unsigned kBits = 11, kBuckets = 1u << kBits;
  scratch->resize(v.size());
  std::vector<std::uint64_t>* from = updates;
  std::vector<std::uint64_t>* to = scratch;
  std::vector<std::size_t> count(kBuckets);
  for (unsigned shift = 0; shift < 64 && (differ >> shift) != 0; shift += kBits) {
    if (((differ >> shift) & (kBuckets - 1)) == 0) continue;  // this digit is the same in all
    std::fill(count.begin(), count.end(), 0);
    for (std::uint64_t u : *from) ++count[(u >> shift) & (kBuckets - 1)];
    std::size_t sum = 0;
    for (std::size_t& n : count) {
      const std::size_t c = n;
      n = sum;
      sum += c;
    }
    for (std::uint64_t u : *from) (*to)[count[(u >> shift) & (kBuckets - 1)]++] = u;
    std::swap(from, to);
  }
  if (from != updates) updates->swap(*scratch);
}

std::size_t BatchOcTree::applySorted(const std::vector<std::uint64_t>& updates) {
  if (updates.empty()) return 0;
  bool created_root = false;
  if (root == nullptr) {
    root = new octomap::OcTreeNode();
    ++tree_size;
    created_root = true;
  }
  std::size_t changed = 0;
  updateRecurs(root, created_root, updates.data(), updates.data() + updates.size(), 0, &changed);
  return changed;
}

bool BatchOcTree::allNoOps(const octomap::OcTreeNode* node, const std::uint64_t* first,
                           const std::uint64_t* last) const {
  const float v = node->getLogOdds();
  for (const std::uint64_t* u = first; u != last; ++u) {
    const bool hit = (*u & 1u) != 0;
    if (hit ? v < clamping_thres_max : v > clamping_thres_min) return false;
  }
  return true;
}

// Mirrors OccupancyOcTreeBase::updateNodeRecurs for the keys in [first, last), which share
// the path down to @p node (at @p depth).
bool BatchOcTree::updateRecurs(octomap::OcTreeNode* node, bool just_created, const std::uint64_t* first,
                               const std::uint64_t* last, unsigned depth, std::size_t* changed) {
  if (depth == tree_depth) {
    // A leaf: exactly one update (keys are unique). updateNode's early abort: no change.
    const bool hit = (*first & 1u) != 0;
    if (!just_created && allNoOps(node, first, last)) return false;
    updateNodeLogOdds(node, hit ? prob_hit_log : prob_miss_log);
    ++*changed;
    return true;
  }
  if (!just_created && !nodeHasChildren(node)) {
    // A pruned node: updateNode's search ends here; keys it would not change are aborted.
    if (allNoOps(node, first, last)) return false;
    expandNode(node);
  }
  const unsigned level = tree_depth - 1 - depth;
  bool any = false;
  while (first != last) {
    const unsigned pos = childAt(*first, level);
    const std::uint64_t* end = first + 1;
    while (end != last && childAt(*end, level) == pos) ++end;
    bool created = false;
    if (!nodeChildExists(node, pos)) {
      createNodeChild(node, pos);
      created = true;
    }
    any |= updateRecurs(getNodeChild(node, pos), created, first, end, depth + 1, changed);
    first = end;
  }
  if (any && !pruneNode(node)) node->updateOccupancyChildren();
  return any;
}

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
