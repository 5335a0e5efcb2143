// OctomapBuilder: a synthetic box room (10 x 8 x 3 m) seen from a few poses gives occupied
// voxels on the walls and free space inside; .bt/.ot round trips; bad input is skipped.
#include "dynamic_fusion_slam/core/mapping/octomap_builder.h"

#include "test_mapping_synthetic.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

namespace {

using dynamic_fusion_slam::core::Pose3;
using namespace dynamic_fusion_slam::core::mapping;

std::string tmpPath(const std::string& name) {
  return ::testing::TempDir() + "dfs_mapping_" + name;
}

/// Distance of @p p to the nearest inner face of the room.
double distanceToFaces(const dfs_test::BoxRoom& room, const Eigen::Vector3f& p) {
  double d = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    d = std::min(d, std::abs(p[a] - room.min[a]));
    d = std::min(d, std::abs(p[a] - room.max[a]));
  }
  return d;
}

void fillRoom(OctomapBuilder* map, const dfs_test::BoxRoom& room) {
  const Eigen::Vector3d poses[] = {{0.0, 0.0, 1.0}, {2.5, 1.5, 1.2}, {-2.5, -1.5, 0.8}, {-3.0, 2.0, 1.5}};
  double yaw = 0.3;
  for (const auto& p : poses) {
    const auto s = dfs_test::boxRoomSweep(room, p, yaw);
    const OctomapInsertStats st = map->insert(s.points_sensor, s.T_map_sensor);
    EXPECT_TRUE(st.inserted);
    EXPECT_EQ(st.used, s.points_sensor.size());
    yaw += 1.1;
  }
}

TEST(MappingOctomapBuilder, OptionsValidate) {
  EXPECT_EQ(OctomapOptions().validate(), "");
  OctomapOptions o;
  o.resolution = 0.0;
  EXPECT_NE(o.validate().find("resolution"), std::string::npos);
  o = OctomapOptions();
  o.prob_hit = 0.4;
  EXPECT_NE(o.validate().find("prob_hit"), std::string::npos);
  o = OctomapOptions();
  o.min_range = 5.0;
  o.max_range = 2.0;
  EXPECT_NE(o.validate().find("max_range"), std::string::npos);
  o = OctomapOptions();
  o.height_filter = true;
  o.min_z = 2.0;
  o.max_z = 1.0;
  EXPECT_NE(o.validate().find("min_z"), std::string::npos);
  EXPECT_THROW(OctomapBuilder{o}, std::invalid_argument);
}

TEST(MappingOctomapBuilder, BoxRoomWallsOccupiedInsideFree) {
  const dfs_test::BoxRoom room;
  OctomapOptions o;
  o.resolution = 0.1;
  OctomapBuilder map(o);
  fillRoom(&map, room);
  EXPECT_EQ(map.scansInserted(), 4u);

  const auto vox = map.occupiedVoxels();
  ASSERT_GT(vox.size(), 1000u);
  // Every occupied voxel centre lies within one voxel diagonal of a face (the hit voxel).
  int near = 0;
  for (const auto& v : vox) near += distanceToFaces(room, v.center) <= 0.1 * std::sqrt(3.0) ? 1 : 0;
  EXPECT_EQ(near, static_cast<int>(vox.size()));
  EXPECT_EQ(map.occupiedCount(), vox.size());
  EXPECT_GT(map.freeCount(), 0u);

  // Wall, floor, ceiling points hit by some ray are occupied.
  EXPECT_EQ(map.query({4.98, 0.0, 1.0}), VoxelState::Occupied);   // +x wall at the sensor height
  EXPECT_EQ(map.query({-4.98, 0.0, 1.0}), VoxelState::Occupied);  // -x wall
  EXPECT_EQ(map.query({0.0, 3.98, 1.0}), VoxelState::Occupied);   // +y wall
  // Inside: free along many rays.
  EXPECT_EQ(map.query({1.0, 0.5, 1.0}), VoxelState::Free);
  EXPECT_EQ(map.query({-1.0, -1.0, 1.2}), VoxelState::Free);
  EXPECT_EQ(map.query({3.0, -2.0, 1.1}), VoxelState::Free);
  // Outside the room: nothing ever seen.
  EXPECT_EQ(map.query({7.0, 0.0, 1.0}), VoxelState::Unknown);
  EXPECT_EQ(map.query({0.0, 0.0, 5.0}), VoxelState::Unknown);

  Eigen::Vector3d lo, hi;
  ASSERT_TRUE(map.occupiedBoundingBox(&lo, &hi));
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(lo[a], room.min[a], 0.21) << "axis " << a;
    EXPECT_NEAR(hi[a], room.max[a], 0.21) << "axis " << a;
  }
  std::printf("box room: %zu occupied, %zu free leaves, %zu bytes\n", map.occupiedCount(),
              map.freeCount(), map.memoryBytes());
}

TEST(MappingOctomapBuilder, MaxRangeTruncatesWithoutOccupiedEnd) {
  const dfs_test::BoxRoom room;
  OctomapOptions o;
  o.max_range = 3.0;  // the walls are farther than 3 m along x
  OctomapBuilder map(o);
  const auto s = dfs_test::boxRoomSweep(room, {0.0, 0.0, 1.5}, 0.0);
  map.insert(s.points_sensor, s.T_map_sensor);
  EXPECT_EQ(map.query({4.98, 0.0, 1.5}), VoxelState::Unknown);
  EXPECT_EQ(map.query({2.0, 0.0, 1.5}), VoxelState::Free);
  for (const auto& v : map.occupiedVoxels())
    EXPECT_LE((v.center.cast<double>() - Eigen::Vector3d(0, 0, 1.5)).norm(), 3.0 + 0.2);
}

TEST(MappingOctomapBuilder, HeightFilterKeepsFloorAndCeilingOut) {
  const dfs_test::BoxRoom room;
  OctomapOptions o;
  o.height_filter = true;
  o.min_z = 0.2;
  o.max_z = 2.8;
  OctomapBuilder map(o);
  const auto s = dfs_test::boxRoomSweep(room, {0.0, 0.0, 1.5}, 0.0, 16, 720, -60.0, 60.0);
  const auto st = map.insert(s.points_sensor, s.T_map_sensor);
  EXPECT_GT(st.height_filtered, 0u);
  EXPECT_GT(st.used, 0u);
  for (const auto& v : map.occupiedVoxels()) {
    EXPECT_GE(v.center.z(), 0.2 - 0.1);
    EXPECT_LE(v.center.z(), 2.8 + 0.1);
  }
}

TEST(MappingOctomapBuilder, BinaryAndFullFilesReadBack) {
  const dfs_test::BoxRoom room;
  OctomapBuilder map;
  fillRoom(&map, room);
  const std::string bt = tmpPath("room.bt"), ot = tmpPath("room.ot");
  ASSERT_EQ(map.writeBinary(bt), "");
  ASSERT_EQ(map.writeFull(ot), "");
  const std::size_t leaves = map.leafCount(), occupied = map.occupiedCount();

  octomap::OcTree from_bt(bt);  // readBinary
  EXPECT_EQ(from_bt.getNumLeafNodes(), leaves);
  EXPECT_DOUBLE_EQ(from_bt.getResolution(), map.options().resolution);
  std::size_t occ_bt = 0;
  for (auto it = from_bt.begin_leafs(); it != from_bt.end_leafs(); ++it) occ_bt += from_bt.isNodeOccupied(*it);
  EXPECT_EQ(occ_bt, occupied);

  std::unique_ptr<octomap::AbstractOcTree> abs(octomap::AbstractOcTree::read(ot));
  ASSERT_TRUE(abs);
  auto* from_ot = dynamic_cast<octomap::OcTree*>(abs.get());
  ASSERT_NE(from_ot, nullptr);
  EXPECT_EQ(from_ot->getNumLeafNodes(), leaves);
  std::size_t occ_ot = 0;
  for (auto it = from_ot->begin_leafs(); it != from_ot->end_leafs(); ++it) occ_ot += from_ot->isNodeOccupied(*it);
  EXPECT_EQ(occ_ot, occupied);
  std::remove(bt.c_str());
  std::remove(ot.c_str());

  EXPECT_NE(map.writeBinary("/nonexistent_dir/x.bt"), "");
  EXPECT_NE(map.writeFull("/nonexistent_dir/x.ot"), "");
}

TEST(MappingOctomapBuilder, BatchInsertionGivesTheReferenceTree) {
  // batch_insertion against octomap's insertPointCloud on the same sweeps: the same leaves
  // with the same values (hence the same occupied end voxels and free space), for both
  // discretize settings and with max-range rays.
  const dfs_test::BoxRoom room;
  for (bool discretize : {true, false}) {
    for (double max_range : {30.0, 4.0}) {
      OctomapOptions o;
      o.discretize = discretize;
      o.max_range = max_range;
      OctomapOptions r = o;
      r.batch_insertion = false;
      OctomapBuilder batch(o), ref(r);
      fillRoom(&batch, room);
      fillRoom(&ref, room);
      fillRoom(&batch, room);  // again: clamped and pruned free space gets revisited
      fillRoom(&ref, room);
      ASSERT_GT(ref.occupiedCount(), 100u);
      EXPECT_EQ(batch.leafCount(), ref.leafCount()) << discretize << " " << max_range;
      EXPECT_EQ(batch.occupiedCount(), ref.occupiedCount()) << discretize << " " << max_range;
      EXPECT_EQ(batch.tree().size(), ref.tree().size());
      const auto a = batch.occupiedVoxels(), b = ref.occupiedVoxels();
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].center, b[i].center);
        EXPECT_EQ(a[i].size, b[i].size);
        EXPECT_EQ(a[i].probability, b[i].probability);
      }
      std::size_t differing = 0;
      for (auto it = ref.tree().begin_leafs(), end = ref.tree().end_leafs(); it != end; ++it) {
        const octomap::OcTreeNode* n = batch.tree().search(it.getKey(), it.getDepth());
        if (!n || n->getLogOdds() != it->getLogOdds()) ++differing;
      }
      EXPECT_EQ(differing, 0u);
    }
  }
}

TEST(MappingOctomapBuilder, NonFiniteAndEmptyInputSkipped) {
  OctomapBuilder map;
  // Empty cloud.
  auto st = map.insert(std::vector<Eigen::Vector3f>{}, Pose3::Identity());
  EXPECT_FALSE(st.inserted);
  EXPECT_EQ(map.leafCount(), 0u);
  // All NaN / Inf.
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<Eigen::Vector3f> bad = {{nan, 0, 0}, {0, inf, 0}, {0, 0, -inf}};
  st = map.insert(bad, Pose3::Identity());
  EXPECT_FALSE(st.inserted);
  EXPECT_EQ(st.non_finite, 3u);
  EXPECT_EQ(map.leafCount(), 0u);
  // Non-finite pose.
  Pose3 T = Pose3::Identity();
  T.translation().x() = std::nan("");
  st = map.insert(std::vector<Eigen::Vector3f>{{1, 0, 0}}, T);
  EXPECT_FALSE(st.inserted);
  EXPECT_EQ(map.leafCount(), 0u);
  // Mixed: only the finite, far enough returns are used.
  std::vector<Eigen::Vector3f> mixed = {{nan, 0, 0}, {2, 0, 0}, {0.1f, 0, 0}, {0, 3, 0}};
  st = map.insert(mixed, Pose3::Identity());
  EXPECT_TRUE(st.inserted);
  EXPECT_EQ(st.used, 2u);
  EXPECT_EQ(st.non_finite, 1u);
  EXPECT_EQ(st.too_close, 1u);
  EXPECT_EQ(map.query({2.0, 0.0, 0.0}), VoxelState::Occupied);
  EXPECT_EQ(map.query({1.0, 0.0, 0.0}), VoxelState::Free);
  map.clear();
  EXPECT_EQ(map.leafCount(), 0u);
}

}  // namespace
