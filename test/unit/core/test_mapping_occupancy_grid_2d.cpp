// OccupancyGrid2D: a synthetic box room gives occupied cells on the walls, free cells inside
// and unknown outside; the array export matches the cell queries; the PNG has the grid's size;
// a slice that excludes everything, NaN points and a bad origin leave the grid untouched.
#include "dynamic_fusion_slam/core/mapping/occupancy_grid_2d.h"

#include "test_mapping_synthetic.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace {

using dynamic_fusion_slam::core::Pose3;
using namespace dynamic_fusion_slam::core::mapping;

/// Highest occupancy in the 3 x 3 cells around (x, y).
int maxAround(const OccupancyGrid2D& g, double x, double y) {
  const double r = g.options().resolution;
  int best = -1;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) best = std::max(best, g.occupancyAt(x + i * r, y + j * r));
  return best;
}

void fillRoom(OccupancyGrid2D* g, const dfs_test::BoxRoom& room) {
  const Eigen::Vector3d poses[] = {{0.0, 0.0, 0.7}, {2.5, 1.5, 0.7}, {-2.5, -1.5, 0.7}};
  for (const auto& p : poses) {
    const auto s = dfs_test::boxRoomSweep(room, p, 0.4, 16, 1800, -15.0, 15.0);
    const GridInsertStats st = g->insert(makeMapScan(s.points_sensor, s.T_map_sensor));
    EXPECT_TRUE(st.inserted);
    EXPECT_GT(st.valid_beams, 1000u);
  }
}

TEST(MappingOccupancyGrid2D, OptionsValidate) {
  EXPECT_EQ(OccupancyGrid2DOptions().validate(), "");
  OccupancyGrid2DOptions o;
  o.slice_min = 2.0;
  o.slice_max = 1.0;
  EXPECT_NE(o.validate().find("slice_min"), std::string::npos);
  o = OccupancyGrid2DOptions();
  o.update_certainty = 0.5;
  EXPECT_NE(o.validate().find("update_certainty"), std::string::npos);
  o = OccupancyGrid2DOptions();
  o.angular_bins = 2;
  EXPECT_NE(o.validate().find("angular_bins"), std::string::npos);
  EXPECT_THROW(OccupancyGrid2D{o}, std::invalid_argument);
}

TEST(MappingOccupancyGrid2D, BoxRoomWallsOccupiedInsideFree) {
  const dfs_test::BoxRoom room;  // x in [-5, 5], y in [-4, 4]
  OccupancyGrid2D g;
  fillRoom(&g, room);
  EXPECT_EQ(g.scansInserted(), 3u);
  // Walls: occupied along all four.
  for (double y : {-3.0, -1.0, 0.5, 2.0, 3.5}) {
    EXPECT_GT(maxAround(g, 5.0, y), 60) << "+x wall at y=" << y;
    EXPECT_GT(maxAround(g, -5.0, y), 60) << "-x wall at y=" << y;
  }
  for (double x : {-4.0, -2.0, 0.0, 1.5, 4.0}) {
    EXPECT_GT(maxAround(g, x, 4.0), 60) << "+y wall at x=" << x;
    EXPECT_GT(maxAround(g, x, -4.0), 60) << "-y wall at x=" << x;
  }
  // Inside: free (below 50 %) on a grid of points away from the walls.
  int inside = 0, free_inside = 0;
  for (double x = -4.5; x <= 4.5; x += 0.5)
    for (double y = -3.5; y <= 3.5; y += 0.5) {
      ++inside;
      const int v = g.occupancyAt(x, y);
      free_inside += (v >= 0 && v < 50) ? 1 : 0;
    }
  EXPECT_EQ(free_inside, inside);
  // Outside the room: never seen.
  EXPECT_EQ(g.occupancyAt(7.0, 0.0), -1);
  EXPECT_EQ(g.occupancyAt(0.0, -6.0), -1);
  EXPECT_EQ(g.occupancyAt(1e6, 0.0), -1);

  const OccupancyArray a = g.toArray();
  ASSERT_EQ(a.data.size(), static_cast<std::size_t>(a.width) * a.height);
  EXPECT_NEAR(a.resolution, 0.1, 1e-6);
  int occupied = 0, freec = 0, unknown = 0;
  for (std::int8_t v : a.data) {
    ASSERT_TRUE(v == -1 || (v >= 0 && v <= 100));
    occupied += v > 60;
    freec += v >= 0 && v < 40;
    unknown += v < 0;
  }
  // The walls' perimeter is 36 m: ~360 cells, one or two deep.
  EXPECT_GT(occupied, 300);
  EXPECT_LT(occupied, 900);
  EXPECT_GT(freec, 6000);  // 80 m^2 inside = 8000 cells
  EXPECT_GT(unknown, 0);
  // The array agrees with the cell queries (centre of cell (i, j)).
  for (int j = 0; j < a.height; j += 37)
    for (int i = 0; i < a.width; i += 41)
      EXPECT_EQ(a.data[static_cast<std::size_t>(j) * a.width + i],
                g.occupancyAt(a.origin_x + (i + 0.5) * a.resolution, a.origin_y + (j + 0.5) * a.resolution));
  std::printf("box room grid: %d x %d cells, %d occupied, %d free, %d unknown\n", a.width, a.height,
              occupied, freec, unknown);
}

TEST(MappingOccupancyGrid2D, PngHasTheGridSize) {
  const dfs_test::BoxRoom room;
  OccupancyGrid2D g;
  fillRoom(&g, room);
  const std::string path = ::testing::TempDir() + "dfs_mapping_grid.png";
  ASSERT_EQ(g.savePng(path), "");
  const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  const OccupancyArray a = g.toArray();
  EXPECT_EQ(img.cols, a.width);
  EXPECT_EQ(img.rows, a.height);
  std::remove(path.c_str());
  EXPECT_NE(g.savePng("/nonexistent_dir/g.png"), "");
}

TEST(MappingOccupancyGrid2D, GrowsToFollowTheSensor) {
  OccupancyGrid2DOptions o;
  o.x_min = -2.0;
  o.x_max = 2.0;
  o.y_min = -2.0;
  o.y_max = 2.0;
  o.max_range = 6.0;
  OccupancyGrid2D g(o);
  dfs_test::BoxRoom room;
  room.min = {10.0, -3.0, 0.0};
  room.max = {20.0, 3.0, 3.0};
  const auto s = dfs_test::boxRoomSweep(room, {15.0, 0.0, 0.7}, 0.0, 16, 1800, -15.0, 15.0);
  ASSERT_TRUE(g.insert(makeMapScan(s.points_sensor, s.T_map_sensor)).inserted);
  EXPECT_GT(maxAround(g, 15.0, 3.0), 60);
  EXPECT_GE(g.occupancyAt(15.0, 0.0), 0);
  EXPECT_LT(g.occupancyAt(15.0, 0.0), 50);
}

TEST(MappingOccupancyGrid2D, BadInputLeavesTheGridUntouched) {
  OccupancyGrid2D g;
  const OccupancyArray before = g.toArray();
  EXPECT_FALSE(g.insert(MapScan()).inserted);  // empty
  const float nan = std::numeric_limits<float>::quiet_NaN();
  MapScan s;
  s.points = {{nan, 1.f, 1.f}, {1.f, nan, 1.f}};
  EXPECT_FALSE(g.insert(s).inserted);  // NaN only
  s.points = {{3.f, 0.f, 5.f}, {3.f, 0.f, 0.05f}};  // above / below the slice
  EXPECT_FALSE(g.insert(s).inserted);
  s.points = {{3.f, 0.f, 1.f}};
  s.origin.x() = nan;  // bad origin
  EXPECT_FALSE(g.insert(s).inserted);
  EXPECT_EQ(g.toArray().data, before.data);
  EXPECT_EQ(g.scansInserted(), 0u);
}

}  // namespace
