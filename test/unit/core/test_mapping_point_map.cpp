// PointMap: voxel decimation (one point per cube, repeated sweeps do not grow the map), range
// gates, max_points, text export readable back, bad input skipped.
#include "dynamic_fusion_slam/core/mapping/point_map.h"

#include "test_mapping_synthetic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

namespace {

using dynamic_fusion_slam::core::Pose3;
using namespace dynamic_fusion_slam::core::mapping;

TEST(MappingPointMap, OptionsValidate) {
  EXPECT_EQ(PointMapOptions().validate(), "");
  PointMapOptions o;
  o.min_distance = 0.0;
  EXPECT_NE(o.validate().find("min_distance"), std::string::npos);
  o = PointMapOptions();
  o.max_points = 0;
  EXPECT_NE(o.validate().find("max_points"), std::string::npos);
  EXPECT_THROW(PointMap{o}, std::invalid_argument);
}

TEST(MappingPointMap, HandComputedDecimation) {
  PointMapOptions o;
  o.min_distance = 1.0;
  o.min_range = 0.5;
  o.max_range = 10.0;
  PointMap map(o);
  MapScan s;
  s.origin = Eigen::Vector3d::Zero();
  // cubes: [1,2)x[0,1)x[0,1) twice, [2,3)x.. once, one too close, one too far, one negative cube
  s.points = {{1.2f, 0.5f, 0.5f}, {1.9f, 0.1f, 0.9f}, {2.5f, 0.5f, 0.5f}, {0.2f, 0.f, 0.f},
              {20.f, 0.f, 0.f}, {-1.5f, -0.5f, 0.5f}};
  const PointMapInsertStats st = map.insert(s);
  EXPECT_EQ(st.added, 3u);
  EXPECT_EQ(st.duplicates, 1u);
  EXPECT_EQ(st.out_of_range, 2u);
  ASSERT_EQ(map.size(), 3u);
  const auto pts = map.points();
  EXPECT_FLOAT_EQ(pts[0].x(), 1.2f);  // the first point of a cube is the one kept
  EXPECT_FLOAT_EQ(pts[1].x(), 2.5f);
  EXPECT_FLOAT_EQ(pts[2].x(), -1.5f);
  // The same sweep again adds nothing.
  const PointMapInsertStats again = map.insert(s);
  EXPECT_EQ(again.added, 0u);
  EXPECT_EQ(again.duplicates, 4u);
  EXPECT_EQ(map.size(), 3u);
}

TEST(MappingPointMap, BoxRoomSweepsBoundedByCubes) {
  const dfs_test::BoxRoom room;
  PointMapOptions o;
  o.min_distance = 0.2;
  PointMap map(o);
  std::size_t after_first = 0;
  const Eigen::Vector3d poses[] = {{0.0, 0.0, 1.0}, {0.05, 0.02, 1.0}, {2.0, 1.0, 1.2}};
  for (const auto& p : poses) {
    const auto sw = dfs_test::boxRoomSweep(room, p, 0.2);
    map.insert(makeMapScan(sw.points_sensor, sw.T_map_sensor));
    if (!after_first) after_first = map.size();
  }
  // Every point on a face; at most one per 0.2 m cube: the room's faces have
  // 2*(10*8 + 10*3 + 8*3) m^2 = 268 m^2, i.e. at most ~ 268/0.04 * 2 cubes (faces on cube
  // boundaries can straddle two layers).
  EXPECT_LE(map.size(), static_cast<std::size_t>(268.0 / 0.04 * 2.0));
  EXPECT_GT(map.size(), after_first);
  std::set<std::tuple<int, int, int>> cubes;
  for (const auto& p : map.points()) {
    double d = 1e9;
    for (int a = 0; a < 3; ++a) d = std::min({d, std::abs(p[a] - room.min[a]), std::abs(p[a] - room.max[a])});
    EXPECT_LT(d, 1e-3);
    EXPECT_TRUE(cubes.insert({static_cast<int>(std::floor(p.x() / 0.2)), static_cast<int>(std::floor(p.y() / 0.2)),
                              static_cast<int>(std::floor(p.z() / 0.2))}).second)
        << "two points in one cube";
  }
  // A nearly identical pose adds only a few new cubes (decimation across sweeps).
  std::printf("box room point map: %zu after the first sweep, %zu after three\n", after_first, map.size());
}

TEST(MappingPointMap, MaxPointsRefusesMore) {
  PointMapOptions o;
  o.max_points = 2;
  o.min_distance = 0.1;
  PointMap map(o);
  MapScan s;
  s.points = {{1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}};
  const auto st = map.insert(s);
  EXPECT_EQ(st.added, 2u);
  EXPECT_EQ(st.refused_full, 2u);
  EXPECT_TRUE(map.full());
  EXPECT_EQ(map.size(), 2u);
}

TEST(MappingPointMap, SaveTextReadsBack) {
  PointMap map;
  MapScan s;
  s.points = {{1.5f, -2.25f, 0.75f}, {3.0f, 4.0f, 1.0f}};
  map.insert(s);
  const std::string path = ::testing::TempDir() + "dfs_mapping_points.txt";
  ASSERT_EQ(map.saveText(path), "");
  std::ifstream f(path);
  std::vector<Eigen::Vector3f> back;
  float x, y, z;
  while (f >> x >> y >> z) back.emplace_back(x, y, z);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_NEAR(back[0].x(), 1.5f, 1e-5);
  EXPECT_NEAR(back[0].y(), -2.25f, 1e-5);
  EXPECT_NEAR(back[1].z(), 1.0f, 1e-5);
  std::remove(path.c_str());
  EXPECT_NE(map.saveText("/nonexistent_dir/p.txt"), "");
}

TEST(MappingPointMap, BadInputSkipped) {
  PointMap map;
  EXPECT_EQ(map.insert(MapScan()).added, 0u);  // empty
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const MapScan all_nan = makeMapScan({{nan, 0, 0}, {0, nan, 1}}, Pose3::Identity());
  EXPECT_EQ(all_nan.non_finite, 2u);
  EXPECT_EQ(map.insert(all_nan).added, 0u);
  MapScan bad_origin;
  bad_origin.origin.x() = nan;
  bad_origin.points = {{1, 0, 0}};
  EXPECT_EQ(map.insert(bad_origin).added, 0u);
  MapScan inside;  // a NaN point that slipped into a MapScan
  inside.points = {{nan, 0, 0}, {1e30f, 0, 0}, {1, 1, 0}};
  const auto st = map.insert(inside);
  EXPECT_EQ(st.non_finite, 1u);
  EXPECT_EQ(st.out_of_range, 1u);
  EXPECT_EQ(st.added, 1u);
  EXPECT_EQ(map.size(), 1u);
  map.clear();
  EXPECT_EQ(map.size(), 0u);
}

}  // namespace
