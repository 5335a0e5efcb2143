// Mapper: input checks with their drop keys, every-N-th decimation, the three maps fed
// together, save() writing the four files (the .bt readable back) and failing visibly.
#include "dynamic_fusion_slam/core/mapping/mapper.h"

#include "test_mapping_synthetic.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cstdio>
#include <fstream>
#include <limits>

namespace {

using dynamic_fusion_slam::core::Pose3;
using namespace dynamic_fusion_slam::core::mapping;

MapScan roomScan(const Eigen::Vector3d& p, double yaw) {
  const auto s = dfs_test::boxRoomSweep(dfs_test::BoxRoom(), p, yaw, 16, 900, -15.0, 15.0);
  return makeMapScan(s.points_sensor, s.T_map_sensor);
}

TEST(MappingMapper, OptionsValidate) {
  EXPECT_EQ(MapperOptions().validate(), "");
  MapperOptions o;
  o.insert_every_n = 0;
  o.octomap.resolution = -1.0;
  const std::string err = o.validate();
  EXPECT_NE(err.find("insert_every_n"), std::string::npos);
  EXPECT_NE(err.find("octomap: resolution"), std::string::npos);
  EXPECT_THROW(Mapper{o}, std::invalid_argument);
}

TEST(MappingMapper, ChecksAndDecimation) {
  MapperOptions o;
  o.insert_every_n = 3;
  Mapper m(o);
  const MapScan good = roomScan({0, 0, 0.7}, 0.0);
  // accepted #0 inserted, #1 #2 skipped, #3 inserted, ...
  const double t0 = 100.0;
  int inserted = 0;
  for (int i = 0; i < 7; ++i) {
    const auto r = m.insert(t0 + 0.1 * i, good);
    EXPECT_TRUE(r.accepted);
    EXPECT_EQ(r.inserted, i % 3 == 0) << i;
    inserted += r.inserted;
    if (r.inserted) {
      EXPECT_TRUE(r.octomap.inserted);
      EXPECT_TRUE(r.grid.inserted);
      EXPECT_GE(r.insert_ms, 0.0);
    }
  }
  EXPECT_EQ(inserted, 3);
  EXPECT_EQ(m.inserted(), 3u);
  EXPECT_EQ(m.accepted(), 7u);
  EXPECT_GT(m.octomap().occupiedCount(), 0u);
  EXPECT_GT(m.points().size(), 0u);

  const double last = m.lastStamp();
  auto r = m.insert(last, good);
  EXPECT_EQ(r.drop_key, "timestamp_duplicate");
  r = m.insert(last - 1.0, good);
  EXPECT_EQ(r.drop_key, "timestamp_backwards");
  r = m.insert(std::numeric_limits<double>::quiet_NaN(), good);
  EXPECT_EQ(r.drop_key, "timestamp_invalid");
  r = m.insert(last + 1.0, MapScan());
  EXPECT_EQ(r.drop_key, "empty");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  r = m.insert(last + 1.0, makeMapScan({{nan, 0, 0}}, Pose3::Identity()));
  EXPECT_EQ(r.drop_key, "all_nan");
  Pose3 bad = Pose3::Identity();
  bad.translation().x() = nan;
  r = m.insert(last + 1.0, makeMapScan({{1, 0, 0}}, bad));
  EXPECT_EQ(r.drop_key, "non_finite_pose");
  EXPECT_FALSE(r.accepted);
  // Drops do not move the last stamp nor the counters.
  EXPECT_DOUBLE_EQ(m.lastStamp(), last);
  EXPECT_EQ(m.accepted(), 7u);
  EXPECT_TRUE(m.insert(last + 0.1, good).accepted);
}

TEST(MappingMapper, SaveWritesFourFiles) {
  Mapper m;
  m.insert(1.0, roomScan({0, 0, 0.7}, 0.0));
  m.insert(1.1, roomScan({1, 1, 0.7}, 0.5));
  m.insert(1.2, roomScan({-2, 1, 0.7}, 1.0));
  const std::string prefix = ::testing::TempDir() + "dfs_mapper_test";
  const MapSaveResult s = m.save(prefix);
  ASSERT_TRUE(s.success) << s.message;
  ASSERT_EQ(s.files.size(), 4u);
  EXPECT_EQ(s.files[0], prefix + ".bt");
  EXPECT_EQ(s.files[1], prefix + ".ot");
  EXPECT_EQ(s.files[2], prefix + "_grid.png");
  EXPECT_EQ(s.files[3], prefix + "_points.txt");
  for (const auto& f : s.files) EXPECT_TRUE(std::ifstream(f).good()) << f;
  octomap::OcTree back(prefix + ".bt");
  EXPECT_EQ(back.getNumLeafNodes(), m.octomap().leafCount());
  std::size_t lines = 0;
  std::ifstream pts(prefix + "_points.txt");
  for (std::string l; std::getline(pts, l);) lines += !l.empty();
  EXPECT_EQ(lines, m.points().size());
  for (const auto& f : s.files) std::remove(f.c_str());

  const MapSaveResult bad = m.save("/nonexistent_dir/x");
  EXPECT_FALSE(bad.success);
  EXPECT_TRUE(bad.files.empty());
  EXPECT_NE(bad.message.find("/nonexistent_dir/x.bt"), std::string::npos);
  EXPECT_FALSE(m.save("").success);
}

}  // namespace
