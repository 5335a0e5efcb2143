// Feature extraction: edges at box corners, planes on walls, occlusion and grazing rejection;
// plane/line consistency tests.
#include "dynamic_fusion_slam/core/lidar/feature_extraction.h"
#include "dynamic_fusion_slam/core/lidar/local_fit.h"
#include "dynamic_fusion_slam/core/lidar/preprocessing.h"

#include "core/test_lidar_synthetic.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::lidar;

namespace {

double segDist(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

/// Distance to the nearest of the 12 edges of any box of the world.
double edgeDistance(const dfs_test::World& w, const Vec3& p) {
  double best = 1e9;
  for (const auto& b : w.boxes) {
    for (int ax = 0; ax < 3; ++ax) {
      const int u = (ax + 1) % 3, v = (ax + 2) % 3;
      for (int i = 0; i < 4; ++i) {
        Vec3 a, c;
        a(ax) = b.lo(ax);
        c(ax) = b.hi(ax);
        a(u) = c(u) = (i & 1) ? b.hi(u) : b.lo(u);
        a(v) = c(v) = (i & 2) ? b.hi(v) : b.lo(v);
        best = std::min(best, segDist(p, a, c));
      }
    }
  }
  return best;
}

/// Distance to the nearest box face.
double surfaceDistance(const dfs_test::World& w, const Vec3& p) {
  double best = 1e9;
  for (const auto& b : w.boxes) {
    const Vec3 q = p.cwiseMax(b.lo).cwiseMin(b.hi);
    const double outside = (p - q).norm();
    double inside = 1e9;
    for (int a = 0; a < 3; ++a) inside = std::min({inside, std::abs(p(a) - b.lo(a)), std::abs(b.hi(a) - p(a))});
    best = std::min(best, outside > 0 ? outside : inside);
  }
  return best;
}

OrganizedScan organise(const LidarSweep& s) {
  OrganizedScan scan;
  PreprocessStats st;
  std::string why;
  PreprocessOptions po;
  EXPECT_TRUE(organizeSweep(s, po, &scan, &st, &why)) << why;
  return scan;
}

}  // namespace

TEST(LidarFeatures, EdgesAtBoxCornersPlanesOnWalls) {
  const auto world = dfs_test::roomWorld();
  dfs_test::SensorModel s;
  s.noise = 0.002;
  const Pose3 T = dfs_test::makePose(0.5, 0.3, 0.0, 0.1);
  const OrganizedScan scan = organise(dfs_test::simulateSweep(world, s, dfs_test::staticPose(T), 0.0));
  FeatureStats st;
  const FeatureSet f = extractFeatures(scan, FeatureOptions(), &st);
  ASSERT_GT(f.edges->size(), 40u);
  ASSERT_GT(f.planes->size(), 500u);
  int edges_near = 0;
  for (const auto& p : *f.edges) {
    if (edgeDistance(world, T * p.getVector3fMap().cast<double>()) < 0.08) ++edges_near;
  }
  int planes_on_face = 0, planes_off_edge = 0;
  for (const auto& p : *f.planes) {
    const Vec3 w = T * p.getVector3fMap().cast<double>();
    if (surfaceDistance(world, w) < 0.01) ++planes_on_face;
    if (edgeDistance(world, w) > 0.05) ++planes_off_edge;
  }
  const double edge_share = double(edges_near) / f.edges->size();
  const double plane_share = double(planes_off_edge) / f.planes->size();
  std::printf("edges %zu (%.1f%% within 8 cm of a box edge), planes %zu (%d on a face, %.1f%% > 5 cm from edges), "
              "occluded %zu grazing %zu\n",
              f.edges->size(), 100 * edge_share, f.planes->size(), planes_on_face, 100 * plane_share, st.occluded,
              st.grazing);
  EXPECT_GT(edge_share, 0.9);
  EXPECT_EQ(planes_on_face, static_cast<int>(f.planes->size()));
  EXPECT_GT(plane_share, 0.97);
  // Every pillar shows edge points on at least two of its vertical edges.
  for (std::size_t b = 1; b <= 4; ++b) {
    const auto& box = world.boxes[b];
    int edges_with_points = 0;
    for (int i = 0; i < 4; ++i) {
      const Vec3 a((i & 1) ? box.hi.x() : box.lo.x(), (i & 2) ? box.hi.y() : box.lo.y(), box.lo.z());
      const Vec3 c(a.x(), a.y(), box.hi.z());
      int n = 0;
      for (const auto& p : *f.edges) n += segDist(T * p.getVector3fMap().cast<double>(), a, c) < 0.08;
      edges_with_points += n >= 2;
    }
    EXPECT_GE(edges_with_points, 2) << "pillar " << b;
  }
  // Dense sets contain the selected ones' kinds.
  EXPECT_GE(f.map_planes->size(), f.planes->size());
  EXPECT_GE(f.map_edges->size(), f.edges->size());
}

TEST(LidarFeatures, CornerOnOneRingAndOcclusionAndGrazing) {
  // One ring: a wall at x = 5 (y from -5 to 0) meeting a wall y = 0... built by hand as an
  // L-shaped profile seen from the origin, azimuth-ordered, plus a near post in front.
  OrganizedScan scan;
  scan.rings.resize(1);
  auto add = [&](double x, double y) {
    ScanPoint p;
    p.x = static_cast<float>(x);
    p.y = static_cast<float>(y);
    p.range = static_cast<float>(std::hypot(x, y));
    p.azimuth = static_cast<float>(std::atan2(y, x));
    p.time = static_cast<float>(scan.rings[0].size() * 1e-4);
    scan.rings[0].push_back(p);
  };
  // Wall x = 4 from azimuth -40 deg to +40 deg, a concave corner at +40 deg onto the wall
  // y = 4*tan(40) (back towards the sensor); 0.5 deg steps.
  const double yc = 4.0 * std::tan(40.0 * M_PI / 180.0);
  for (double az = -40.0; az <= 80.0; az += 0.5) {
    const double a = az * M_PI / 180.0;
    if (az <= 40.0) {
      add(4.0, 4.0 * std::tan(a));
    } else {
      add(yc / std::tan(a), yc);
    }
  }
  FeatureOptions o;
  o.sectors_per_ring = 1;
  o.max_edges_per_sector = 1;
  FeatureStats st;
  FeatureSet f = extractFeatures(scan, o, &st);
  ASSERT_EQ(f.edges->size(), 1u);
  EXPECT_NEAR((*f.edges)[0].x, 4.0, 0.05);
  EXPECT_NEAR((*f.edges)[0].y, yc, 0.05);
  EXPECT_GT(f.planes->size(), 5u);
  for (const auto& p : *f.planes) EXPECT_TRUE(std::abs(p.x - 4.0) < 1e-3 || std::abs(p.y - yc) < 1e-3);

  // Occlusion: a post at range 2 in front of the wall (azimuth -2..2 deg): the wall points
  // right next to it are blocked, the post's boundary is an edge, no wall point next to the
  // shadow is chosen as an edge.
  scan.rings[0].clear();
  for (double az = -30.0; az <= 30.0; az += 0.5) {
    const double a = az * M_PI / 180.0;
    const double r = std::abs(az) <= 2.0 ? 2.0 / std::cos(a) : 4.0 / std::cos(a);
    add(r * std::cos(a), r * std::sin(a));
  }
  o.max_edges_per_sector = 4;
  f = extractFeatures(scan, o, &st);
  EXPECT_GT(st.occluded, 0u);
  for (const auto& p : *f.edges) EXPECT_LT(std::hypot(p.x, p.y), 3.0) << "an edge on the shadowed wall";

  // Grazing: a wall almost parallel to the beams (y = 0.3, far along x).
  scan.rings[0].clear();
  for (double az = 1.0; az <= 10.0; az += 0.2) {
    const double a = az * M_PI / 180.0;
    add(0.3 / std::tan(a), 0.3);
  }
  f = extractFeatures(scan, o, &st);
  EXPECT_GT(st.grazing, 10u);
}

TEST(LidarFeatures, EmptyAndTinyScans) {
  OrganizedScan empty;
  FeatureStats st;
  FeatureSet f = extractFeatures(empty, FeatureOptions(), &st);
  EXPECT_TRUE(f.edges->empty());
  EXPECT_TRUE(f.planes->empty());
  OrganizedScan tiny;
  tiny.rings.resize(3);
  tiny.rings[1].resize(4);
  f = extractFeatures(tiny, FeatureOptions(), &st);
  EXPECT_TRUE(f.planes->empty());
  FeatureOptions bad;
  bad.plane_threshold = 0.9;
  EXPECT_NE(bad.validate(), "");
  EXPECT_EQ(FeatureOptions().validate(), "");
}

TEST(LidarLocalFit, PlaneAndLineTests) {
  Cloud c;
  auto push = [&](double x, double y, double z) {
    PointT p;
    p.x = x;
    p.y = y;
    p.z = z;
    c.push_back(p);
  };
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) push(0.2 * i, 0.2 * j, 1.0 + 0.001 * ((i + j) % 2));
  }
  std::vector<int> idx(9);
  for (int i = 0; i < 9; ++i) idx[i] = i;
  LocalFitOptions o;
  const PlaneFit pf = fitPlane(c, idx, o);
  ASSERT_TRUE(pf.ok);
  EXPECT_NEAR(std::abs(pf.normal.z()), 1.0, 1e-3);
  EXPECT_NEAR(std::abs(pf.d), 1.0, 2e-3);
  EXPECT_FALSE(fitLine(c, idx, o).ok);  // a patch is not a line
  // Collinear points: a line, not a plane.
  Cloud l;
  for (int i = 0; i < 6; ++i) {
    PointT p;
    p.x = 0.1 * i;
    p.y = 0.002 * (i % 2);
    p.z = 0.5;
    l.push_back(p);
  }
  std::vector<int> li = {0, 1, 2, 3, 4, 5};
  const LineFit lf = fitLine(l, li, o);
  ASSERT_TRUE(lf.ok);
  EXPECT_NEAR(std::abs(lf.direction.x()), 1.0, 1e-3);
  EXPECT_FALSE(fitPlane(l, li, o).ok);
  // Two perpendicular faces (a corner) are neither a plane nor a line.
  Cloud k;
  for (int i = 0; i < 4; ++i) {
    PointT p;
    p.x = 0.1 * i;
    p.y = 0;
    p.z = 0;
    k.push_back(p);
    p.x = 0;
    p.y = 0;
    p.z = 0.1 * (i + 1);
    k.push_back(p);
    p.x = 0.1 * i;
    p.y = 0.3;
    p.z = 0.3;
    k.push_back(p);
  }
  std::vector<int> ki(k.size());
  for (std::size_t i = 0; i < k.size(); ++i) ki[i] = static_cast<int>(i);
  EXPECT_FALSE(fitPlane(k, ki, o).ok);
  EXPECT_FALSE(fitLine(k, ki, o).ok);
  EXPECT_FALSE(fitPlane(c, {0, 1}, o).ok);
  EXPECT_FALSE(fitLine(c, {}, o).ok);
}
