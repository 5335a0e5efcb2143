// MapScan: rigid transform, NaN/Inf dropped, deskew between two poses against hand-computed
// positions, pose interpolation.
#include "dynamic_fusion_slam/core/mapping/map_scan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using dynamic_fusion_slam::core::Pose3;
using namespace dynamic_fusion_slam::core::mapping;

Pose3 pose(double x, double y, double z, double yaw) {
  Pose3 T = Pose3::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

TEST(MappingMapScan, RigidTransformAndNonFinite) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const MapScan s = makeMapScan({{1, 0, 0}, {nan, 0, 0}, {0, 2, 1}}, pose(1, 2, 3, M_PI / 2));
  EXPECT_EQ(s.input_points, 3u);
  EXPECT_EQ(s.non_finite, 1u);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_TRUE(s.origin.isApprox(Eigen::Vector3d(1, 2, 3)));
  // yaw 90 deg: sensor x -> map y, sensor y -> map -x.
  EXPECT_NEAR(s.points[0].x(), 1.0, 1e-6);
  EXPECT_NEAR(s.points[0].y(), 3.0, 1e-6);
  EXPECT_NEAR(s.points[0].z(), 3.0, 1e-6);
  EXPECT_NEAR(s.points[1].x(), -1.0, 1e-6);
  EXPECT_NEAR(s.points[1].y(), 2.0, 1e-6);
  EXPECT_NEAR(s.points[1].z(), 4.0, 1e-6);
  EXPECT_TRUE(s.valid());
}

TEST(MappingMapScan, NonFinitePoseGivesAnInvalidScan) {
  Pose3 T = Pose3::Identity();
  T.translation().y() = std::numeric_limits<double>::infinity();
  const MapScan s = makeMapScan({{1, 0, 0}}, T);
  EXPECT_FALSE(s.valid());
  EXPECT_EQ(s.non_finite, 1u);
  EXPECT_TRUE(s.points.empty());
  EXPECT_FALSE(makeMapScan({}, Pose3::Identity()).valid());
}

TEST(MappingMapScan, InterpolatePose) {
  const Pose3 a = pose(0, 0, 0, 0.0), b = pose(2, 0, 0, 1.0);
  const Pose3 m = interpolatePose(a, b, 0.5);
  EXPECT_TRUE(m.translation().isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_NEAR(Eigen::AngleAxisd(m.linear()).angle(), 0.5, 1e-9);
  EXPECT_TRUE(interpolatePose(a, b, -1.0).isApprox(a));  // clamped
  EXPECT_TRUE(interpolatePose(a, b, 2.0).isApprox(b));
}

TEST(MappingMapScan, DeskewMovesEachPointWithItsTime) {
  // The sensor moves 1 m along x over a 0.1 s sweep; the same sensor-frame point measured at
  // the start, middle and end lands 0, 0.5 and 1 m further along x.
  const Pose3 a = pose(0, 0, 0, 0.0), b = pose(1, 0, 0, 0.0);
  const std::vector<Eigen::Vector3f> pts = {{5, 0, 0}, {5, 0, 0}, {5, 0, 0}, {5, 0, 0}};
  const std::vector<float> t = {0.f, 0.05f, 0.1f, 0.5f /* beyond: clamped */};
  const MapScan s = makeDeskewedMapScan(pts, t, a, b, 0.1);
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_NEAR(s.points[0].x(), 5.0, 1e-5);
  EXPECT_NEAR(s.points[1].x(), 5.5, 1e-5);
  EXPECT_NEAR(s.points[2].x(), 6.0, 1e-5);
  EXPECT_NEAR(s.points[3].x(), 6.0, 1e-5);
  EXPECT_TRUE(s.origin.isApprox(Eigen::Vector3d(0.5, 0, 0)));  // mid-sweep
  // Rotation: 90 deg of yaw over the sweep; a point on the sensor x axis at the end is on map y.
  const MapScan r = makeDeskewedMapScan({{2, 0, 0}}, {0.1f}, a, pose(0, 0, 0, M_PI / 2), 0.1);
  EXPECT_NEAR(r.points[0].x(), 0.0, 1e-5);
  EXPECT_NEAR(r.points[0].y(), 2.0, 1e-5);
  // Mismatched times or no duration: the start pose for every point.
  const MapScan n = makeDeskewedMapScan(pts, {0.1f}, a, b, 0.1);
  for (const auto& p : n.points) EXPECT_NEAR(p.x(), 5.0, 1e-6);
  const MapScan z = makeDeskewedMapScan(pts, t, a, b, 0.0);
  for (const auto& p : z.points) EXPECT_NEAR(p.x(), 5.0, 1e-6);
  // NaN time: treated as the sweep start.
  const MapScan q = makeDeskewedMapScan({{5, 0, 0}}, {std::nanf("")}, a, b, 0.1);
  EXPECT_NEAR(q.points[0].x(), 5.0, 1e-5);
}

}  // namespace
