// SweepRayKeys: on synthetic box-room sweeps the free and occupied key sets equal octomap's
// computeDiscreteUpdate / computeUpdate (with and without discretize, with max-range rays),
// also through the hash-set fallback; the output is sorted and unique.
#include "dynamic_fusion_slam/core/mapping/sweep_ray_keys.h"

#include "dynamic_fusion_slam/core/mapping/octree_batch_update.h"
#include "test_mapping_synthetic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace {

using namespace dynamic_fusion_slam::core::mapping;

struct Sets {
  std::vector<std::uint64_t> free, occupied;  // Morton codes, sorted
};

Sets fromUpdates(const std::vector<std::uint64_t>& updates) {
  Sets s;
  for (std::uint64_t u : updates) ((u & 1u) ? s.occupied : s.free).push_back(u >> 1);
  return s;
}

Sets fromOctomap(const octomap::OcTree& tree, const Eigen::Vector3f& o, const std::vector<Eigen::Vector3f>& pts,
                 double max_range, bool discretize) {
  octomap::Pointcloud cloud;
  for (const auto& p : pts) cloud.push_back(p.x(), p.y(), p.z());
  octomap::KeySet free_cells, occupied_cells;
  octomap::OcTree& t = const_cast<octomap::OcTree&>(tree);  // compute*Update only read the tree
  const octomap::point3d origin(o.x(), o.y(), o.z());
  if (discretize)
    t.computeDiscreteUpdate(cloud, origin, free_cells, occupied_cells, max_range);
  else
    t.computeUpdate(cloud, origin, free_cells, occupied_cells, max_range);
  Sets s;
  for (const auto& k : free_cells) s.free.push_back(mortonCode(k));
  for (const auto& k : occupied_cells) s.occupied.push_back(mortonCode(k));
  std::sort(s.free.begin(), s.free.end());
  std::sort(s.occupied.begin(), s.occupied.end());
  return s;
}

std::vector<Eigen::Vector3f> inMap(const dfs_test::SyntheticSweep& s) {
  std::vector<Eigen::Vector3f> out;
  const Eigen::Isometry3f T = s.T_map_sensor.cast<float>();
  for (const auto& p : s.points_sensor) out.push_back(T * p);
  return out;
}

void expectSameAsOctomap(std::uint64_t max_bitset_voxels, bool expect_fallback) {
  const dfs_test::BoxRoom room;
  octomap::OcTree tree(0.1);
  SweepRayKeys keys(max_bitset_voxels);
  std::vector<std::uint64_t> updates;
  const Eigen::Vector3d positions[] = {{0.0, 0.0, 1.0}, {2.5, 1.5, 1.2}, {-3.1, -2.2, 0.7}};
  for (const auto& pos : positions) {
    const auto s = dfs_test::boxRoomSweep(room, pos, 0.4, 16, 360);
    const auto pts = inMap(s);
    const Eigen::Vector3f o = pos.cast<float>();
    for (bool discretize : {true, false}) {
      for (double max_range : {30.0, 4.0}) {
        const SweepKeyCounts c = keys.compute(tree, o, pts, max_range, discretize, &updates);
        EXPECT_EQ(c.hash_fallback, expect_fallback);
        EXPECT_TRUE(std::is_sorted(updates.begin(), updates.end()));
        EXPECT_EQ(std::adjacent_find(updates.begin(), updates.end()), updates.end());
        const Sets mine = fromUpdates(updates), ref = fromOctomap(tree, o, pts, max_range, discretize);
        EXPECT_EQ(mine.occupied, ref.occupied) << "discretize " << discretize << " max_range " << max_range;
        EXPECT_EQ(mine.free, ref.free) << "discretize " << discretize << " max_range " << max_range;
        EXPECT_EQ(c.occupied, ref.occupied.size());
        EXPECT_EQ(c.free, ref.free.size());
        EXPECT_GT(c.free, 1000u);
        if (max_range > 20.0) {
          EXPECT_GT(c.occupied, 500u);
        }
        if (discretize) {
          EXPECT_LT(c.rays, pts.size());
        } else {
          EXPECT_EQ(c.rays, pts.size());
        }
      }
    }
  }
}

TEST(MappingSweepRayKeys, SameKeysAsOctomapComputeUpdate) { expectSameAsOctomap(SweepRayKeys::kMaxBitSetVoxels, false); }

TEST(MappingSweepRayKeys, HashFallbackGivesTheSameKeys) { expectSameAsOctomap(1000, true); }

TEST(MappingSweepRayKeys, OriginOutsideTreeOrNoPoints) {
  octomap::OcTree tree(0.1);  // keys span +-3276.8 m
  SweepRayKeys keys;
  std::vector<std::uint64_t> updates = {42};
  SweepKeyCounts c = keys.compute(tree, Eigen::Vector3f(1e5f, 0, 0), {{1, 0, 0}}, 30.0, true, &updates);
  EXPECT_TRUE(updates.empty());
  EXPECT_EQ(c.outside, 1u);
  c = keys.compute(tree, Eigen::Vector3f(0, 0, 0), {}, 30.0, true, &updates);
  EXPECT_TRUE(updates.empty());
  EXPECT_EQ(c.rays, 0u);
  // A return outside the key range is dropped; the others are kept.
  c = keys.compute(tree, Eigen::Vector3f(0, 0, 0), {{1e5f, 0, 0}, {1, 0, 0}}, 1e6, true, &updates);
  EXPECT_EQ(c.outside, 1u);
  EXPECT_EQ(c.occupied, 1u);
  EXPECT_EQ(c.rays, 1u);
}

}  // namespace
