// Preprocessing: NaN/Inf and range filtering, ring recovery from elevation, time recovery
// from azimuth, ring sorting, voxel downsampling, bad input.
#include "dynamic_fusion_slam/core/lidar/preprocessing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace dynamic_fusion_slam::core::lidar;

namespace {
LidarPoint pt(double range, double az_deg, double el_deg, std::uint16_t ring = 0, float time = 0.f) {
  const double a = az_deg * M_PI / 180.0, e = el_deg * M_PI / 180.0;
  LidarPoint p;
  p.x = static_cast<float>(range * std::cos(e) * std::cos(a));
  p.y = static_cast<float>(range * std::cos(e) * std::sin(a));
  p.z = static_cast<float>(range * std::sin(e));
  p.ring = ring;
  p.time = time;
  return p;
}
}  // namespace

TEST(LidarPreprocessing, FiltersNonFiniteAndRange) {
  PreprocessOptions o;
  o.min_range = 1.0;
  o.max_range = 50.0;
  LidarSweep s;
  s.has_ring = s.has_time = true;
  s.points.push_back(pt(10, 0, 1, 8, 0.00f));
  s.points.push_back(pt(0.5, 10, 1, 8, 0.01f));   // too close
  s.points.push_back(pt(500, 20, 1, 8, 0.02f));   // absurd
  LidarPoint nan = pt(10, 30, 1, 8, 0.03f);
  nan.y = std::numeric_limits<float>::quiet_NaN();
  s.points.push_back(nan);
  LidarPoint inf = pt(10, 40, 1, 8, 0.04f);
  inf.z = std::numeric_limits<float>::infinity();
  s.points.push_back(inf);
  s.points.push_back(pt(20, 50, 1, 99, 0.05f));   // ring out of range
  s.points.push_back(pt(20, 60, 1, 3, 0.06f));
  OrganizedScan scan;
  PreprocessStats st;
  std::string why;
  ASSERT_TRUE(organizeSweep(s, o, &scan, &st, &why)) << why;
  EXPECT_EQ(st.input_points, 7u);
  EXPECT_EQ(st.non_finite, 2u);
  EXPECT_EQ(st.out_of_range, 2u);
  EXPECT_EQ(st.bad_ring, 1u);
  EXPECT_EQ(st.kept_points, 2u);
  EXPECT_EQ(scan.size(), 2u);
  EXPECT_EQ(scan.rings[8].size(), 1u);
  EXPECT_EQ(scan.rings[3].size(), 1u);
  EXPECT_NEAR(scan.rings[8][0].range, 10.0, 1e-4);
  EXPECT_NEAR(scan.duration, 0.06, 1e-6);
  EXPECT_FALSE(st.ring_recovered);
  EXPECT_FALSE(st.time_recovered);
}

TEST(LidarPreprocessing, RingFromElevation) {
  PreprocessOptions o;  // 16 rings, -15..15 deg: 2 deg spacing
  EXPECT_EQ(ringFromElevation(10, 0, 10 * std::tan(-15 * M_PI / 180), o), 0);
  EXPECT_EQ(ringFromElevation(10, 0, 10 * std::tan(15 * M_PI / 180), o), 15);
  EXPECT_EQ(ringFromElevation(10, 0, 10 * std::tan(1.2 * M_PI / 180), o), 8);   // -15 + 16
  EXPECT_EQ(ringFromElevation(10, 0, 10 * std::tan(0.8 * M_PI / 180), o), 8);
  EXPECT_EQ(ringFromElevation(10, 0, 10 * std::tan(-0.8 * M_PI / 180), o), 7);
  EXPECT_EQ(ringFromElevation(10, 0, 10 * std::tan(20 * M_PI / 180), o), -1);  // above the FOV
  // KITTI-like HDL-64: 64 rings, -24.8 .. 2 deg.
  o.num_rings = 64;
  o.vertical_fov_min_deg = -24.8;
  o.vertical_fov_max_deg = 2.0;
  EXPECT_EQ(ringFromElevation(10, 0, 10 * std::tan(-24.8 * M_PI / 180), o), 0);
  EXPECT_EQ(ringFromElevation(0, 10, 10 * std::tan(2.0 * M_PI / 180), o), 63);
}

TEST(LidarPreprocessing, RecoversRingsAndTimesAndSortsRings) {
  PreprocessOptions o;
  o.sweep_period = 0.1;
  o.clockwise = true;
  LidarSweep s;
  s.has_ring = s.has_time = false;
  // Clockwise: azimuth decreases with time. Start at +90 deg, given out of order per ring.
  s.points.push_back(pt(10, 90, -15));
  s.points.push_back(pt(10, -90, -15));  // half a turn later
  s.points.push_back(pt(10, 0, -15));    // a quarter turn
  s.points.push_back(pt(10, 0, 15));
  s.points.push_back(pt(10, 180, 15));
  OrganizedScan scan;
  PreprocessStats st;
  std::string why;
  ASSERT_TRUE(organizeSweep(s, o, &scan, &st, &why)) << why;
  EXPECT_TRUE(st.ring_recovered);
  EXPECT_TRUE(st.time_recovered);
  EXPECT_FALSE(st.note.empty());
  ASSERT_EQ(scan.rings[0].size(), 3u);
  ASSERT_EQ(scan.rings[15].size(), 2u);
  EXPECT_NEAR(scan.rings[0][0].time, 0.0, 1e-6);
  EXPECT_NEAR(scan.rings[0][1].time, 0.025, 1e-5);
  EXPECT_NEAR(scan.rings[0][2].time, 0.05, 1e-5);
  EXPECT_NEAR(scan.rings[15][0].time, 0.025, 1e-5);  // azimuth 0
  EXPECT_NEAR(scan.rings[15][1].time, 0.075, 1e-5);  // azimuth 180
  // Times present but garbage: recovered the same way, with a note.
  s.has_time = true;
  for (auto& p : s.points) p.time = -1.f;
  ASSERT_TRUE(organizeSweep(s, o, &scan, &st, &why));
  EXPECT_TRUE(st.time_recovered);
  EXPECT_NE(st.note.find("time"), std::string::npos);
  // Times all identical (driver fills zeros): recovered too.
  for (auto& p : s.points) p.time = 0.f;
  ASSERT_TRUE(organizeSweep(s, o, &scan, &st, &why));
  EXPECT_TRUE(st.time_recovered);
}

TEST(LidarPreprocessing, BadInput) {
  PreprocessOptions o;
  OrganizedScan scan;
  PreprocessStats st;
  std::string why;
  LidarSweep s;
  EXPECT_FALSE(organizeSweep(s, o, &scan, &st, &why));
  EXPECT_NE(why.find("empty"), std::string::npos);
  s.points.resize(10);
  for (auto& p : s.points) p.x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(organizeSweep(s, o, &scan, &st, &why));
  EXPECT_NE(why.find("NaN"), std::string::npos);
  for (auto& p : s.points) p = pt(1e6, 0, 0);
  EXPECT_FALSE(organizeSweep(s, o, &scan, &st, &why));
  EXPECT_NE(why.find("out of range"), std::string::npos);
  s.points.assign(3, pt(10, 0, 0));
  s.stamp = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(organizeSweep(s, o, &scan, &st, &why));
  EXPECT_EQ(scan.size(), 0u);
  PreprocessOptions bad;
  bad.max_range = 0.1;
  bad.num_rings = 0;
  EXPECT_NE(bad.validate().find("max_range"), std::string::npos);
  EXPECT_NE(bad.validate().find("num_rings"), std::string::npos);
  EXPECT_EQ(PreprocessOptions().validate(), "");
}

TEST(LidarPreprocessing, VoxelDownsample) {
  Cloud c;
  auto push = [&](float x, float y, float z, float i) {
    PointT p;
    p.x = x;
    p.y = y;
    p.z = z;
    p.intensity = i;
    c.push_back(p);
  };
  push(0.1f, 0.1f, 0.1f, 10);
  push(0.3f, 0.3f, 0.3f, 20);   // same 0.5 m voxel
  push(0.7f, 0.1f, 0.1f, 30);   // next voxel in x
  push(-0.1f, 0.1f, 0.1f, 40);  // negative side
  push(std::numeric_limits<float>::quiet_NaN(), 0, 0, 0);
  push(1e9f, 0, 0, 0);          // beyond the key range
  Cloud::Ptr d = voxelDownsample(c, 0.5);
  ASSERT_EQ(d->size(), 3u);
  bool found = false;
  for (const auto& p : *d) {
    if (std::abs(p.x - 0.2f) < 1e-5 && std::abs(p.intensity - 15.f) < 1e-4) found = true;
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(voxelDownsample(c, 0.0)->size(), c.size());
  EXPECT_TRUE(voxelDownsample(Cloud(), 0.2)->empty());
}
