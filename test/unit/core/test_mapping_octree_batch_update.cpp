// BatchOcTree / mortonCode: the Morton code follows octomap's child order; one sorted pass
// gives the tree octomap's updateNode gives for the same keys (leaves, values, pruning),
// including clamped and pruned nodes and keys spread over distant branches.
#include "dynamic_fusion_slam/core/mapping/octree_batch_update.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

namespace {

using namespace dynamic_fusion_slam::core::mapping;

/// Every leaf of @p t as (depth, key) -> log-odds.
std::map<std::tuple<unsigned, unsigned, unsigned, unsigned>, float> leaves(const octomap::OcTree& t) {
  std::map<std::tuple<unsigned, unsigned, unsigned, unsigned>, float> out;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getKey();
    out[std::make_tuple(it.getDepth(), k[0], k[1], k[2])] = it->getLogOdds();
  }
  return out;
}

void expectSameTree(const octomap::OcTree& a, const octomap::OcTree& b) {
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.getNumLeafNodes(), b.getNumLeafNodes());
  EXPECT_EQ(leaves(a), leaves(b));
  // Inner nodes carry the maximum of their children in both.
  ASSERT_EQ(a.getRoot() == nullptr, b.getRoot() == nullptr);
  if (a.getRoot()) {
    EXPECT_FLOAT_EQ(a.getRoot()->getLogOdds(), b.getRoot()->getLogOdds());
  }
}

/// Applies (key, hit) pairs both ways: BatchOcTree::applySorted and OcTree::updateNode.
void applyBoth(const std::vector<std::pair<octomap::OcTreeKey, bool>>& ups, BatchOcTree* batch,
               octomap::OcTree* ref) {
  std::vector<std::uint64_t> enc;
  for (const auto& u : ups) enc.push_back(encodeUpdate(u.first, u.second));
  std::sort(enc.begin(), enc.end());
  batch->applySorted(enc);
  for (const auto& u : ups) ref->updateNode(u.first, u.second, false);
}

TEST(MappingOctreeBatchUpdate, MortonCodeFollowsChildIndex) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> d(0, 65535);
  for (int i = 0; i < 1000; ++i) {
    const octomap::OcTreeKey k(d(rng), d(rng), d(rng));
    const std::uint64_t c = mortonCode(k);
    EXPECT_EQ(mortonKey(c), k);
    for (unsigned level = 0; level < 16; ++level)
      ASSERT_EQ((c >> (3 * level)) & 7u, octomap::computeChildIdx(k, level)) << "level " << level;
  }
  EXPECT_EQ(mortonCode(octomap::OcTreeKey(0, 0, 0)), 0u);
  EXPECT_EQ(mortonCode(octomap::OcTreeKey(1, 0, 0)), 1u);
  EXPECT_EQ(mortonCode(octomap::OcTreeKey(0, 1, 0)), 2u);
  EXPECT_EQ(mortonCode(octomap::OcTreeKey(0, 0, 1)), 4u);
}

TEST(MappingOctreeBatchUpdate, SortUpdatesAsStdSort) {
  std::mt19937_64 rng(11);
  std::vector<std::uint64_t> scratch;
  for (std::size_t n : {0u, 1u, 2u, 17u, 5000u, 100000u}) {
    for (int spread : {0, 1, 2}) {
      std::vector<std::uint64_t> v(n);
      for (auto& u : v) {
        const std::uint64_t r = rng();
        // A sweep's box (high bits shared), a wide range, or all bits.
        u = spread == 0 ? (0x123456789ull << 20) | (r & 0xfffff) : spread == 1 ? r >> 15 : r;
      }
      if (n > 4) v[3] = v[1];  // a repeated value
      std::vector<std::uint64_t> expected = v;
      std::sort(expected.begin(), expected.end());
      sortUpdates(&v, &scratch);
      EXPECT_EQ(v, expected) << n << " " << spread;
    }
  }
}

TEST(MappingOctreeBatchUpdate, SameTreeAsUpdateNodeOverRepeatedSweeps) {
  // A dense block (so free space clamps and prunes), a sparse far cloud and a few hits that
  // flip voxels back and forth, repeated so pruned nodes get expanded again.
  BatchOcTree batch(0.1);
  octomap::OcTree ref(0.1);
  std::mt19937 rng(7);
  for (int sweep = 0; sweep < 12; ++sweep) {
    std::set<octomap::OcTreeKey, bool (*)(const octomap::OcTreeKey&, const octomap::OcTreeKey&)> used(
        [](const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
          return std::make_tuple(a[0], a[1], a[2]) < std::make_tuple(b[0], b[1], b[2]);
        });
    std::vector<std::pair<octomap::OcTreeKey, bool>> ups;
    auto add = [&](const octomap::OcTreeKey& k, bool hit) {
      if (used.insert(k).second) ups.emplace_back(k, hit);
    };
    // Hits first: they win over misses of the same key, as in a sweep.
    std::uniform_int_distribution<int> hx(32760, 32775);
    for (int i = 0; i < 60; ++i) add(octomap::OcTreeKey(hx(rng), hx(rng), hx(rng)), (sweep + i) % 3 != 0);
    for (unsigned x = 32752; x < 32784; ++x)
      for (unsigned y = 32752; y < 32784; ++y)
        for (unsigned z = 32760; z < 32768; ++z) add(octomap::OcTreeKey(x, y, z), false);
    std::uniform_int_distribution<int> far(100, 65000);
    for (int i = 0; i < 300; ++i) add(octomap::OcTreeKey(far(rng), far(rng), far(rng)), i % 2 == 0);
    applyBoth(ups, &batch, &ref);
    expectSameTree(batch, ref);
  }
  EXPECT_GT(batch.getNumLeafNodes(), 300u);
  // Pruning happened: far fewer leaves than the 8192 voxels of the clamped block.
  EXPECT_LT(batch.getNumLeafNodes(), 8192u + 700u);
}

TEST(MappingOctreeBatchUpdate, ClampedVoxelsAndEmptyInput) {
  BatchOcTree t(0.2);
  EXPECT_EQ(t.applySorted({}), 0u);
  EXPECT_EQ(t.getRoot(), nullptr);
  const octomap::OcTreeKey k(40000, 20000, 30000);
  std::size_t changed = 0;
  for (int i = 0; i < 30; ++i) changed += t.applySorted({encodeUpdate(k, true)});
  // The leaf reaches clamping_max after a few hits; later hits change nothing.
  EXPECT_LT(changed, 30u);
  EXPECT_GT(changed, 0u);
  const octomap::OcTreeNode* n = t.search(k);
  ASSERT_NE(n, nullptr);
  EXPECT_FLOAT_EQ(n->getLogOdds(), t.getClampingThresMaxLog());
  EXPECT_TRUE(t.isNodeOccupied(n));
  EXPECT_FLOAT_EQ(t.getRoot()->getLogOdds(), t.getClampingThresMaxLog());
}

}  // namespace
