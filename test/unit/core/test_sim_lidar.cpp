// LiDAR ray caster against analytic ranges in a box room, ring geometry, per-point times,
// motion distortion, fog, intensity, and bad poses.
#include "dynamic_fusion_slam/core/sim/lidar_simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;

namespace {

constexpr double kX = 5.0, kY = 4.0, kZ = 3.0;  // room [-5,5] x [-4,4] x [0,3]

/// A closed box room built from six quads.
void buildRoom(World& w, double reflectivity = 0.6) {
  std::mt19937_64 rng(1);
  w.addTexture(Texture::generate(TextureStyle::Noise, 1.0, 0.5, 0.5, rng, 32));
  Material m;
  m.reflectivity = reflectivity;
  const int mat = w.addMaterial(m);
  w.addPrimitive(Primitive::quad(Vec3(-kX, -kY, 0), Vec3(2 * kX, 0, 0), Vec3(0, 2 * kY, 0), mat));
  w.addPrimitive(Primitive::quad(Vec3(-kX, -kY, kZ), Vec3(0, 2 * kY, 0), Vec3(2 * kX, 0, 0), mat));
  w.addPrimitive(Primitive::quad(Vec3(-kX, -kY, 0), Vec3(0, 0, kZ), Vec3(2 * kX, 0, 0), mat));
  w.addPrimitive(Primitive::quad(Vec3(-kX, kY, 0), Vec3(2 * kX, 0, 0), Vec3(0, 0, kZ), mat));
  w.addPrimitive(Primitive::quad(Vec3(-kX, -kY, 0), Vec3(0, 2 * kY, 0), Vec3(0, 0, kZ), mat));
  w.addPrimitive(Primitive::quad(Vec3(kX, -kY, 0), Vec3(0, 0, kZ), Vec3(0, 2 * kY, 0), mat));
  w.finalize();
}

/// Distance from o along unit d to the room boundary (o inside).
double analyticRange(const Vec3& o, const Vec3& d) {
  double best = std::numeric_limits<double>::infinity();
  const Vec3 lo(-kX, -kY, 0), hi(kX, kY, kZ);
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) continue;
    const double t = ((d[a] > 0 ? hi[a] : lo[a]) - o[a]) / d[a];
    if (t > 0) best = std::min(best, t);
  }
  return best;
}

LidarOptions noiseless() {
  LidarOptions o;
  o.range_noise = 0.0;
  o.intensity_noise = 0.0;
  o.columns = 900;
  return o;
}

Pose3 at(const Vec3& p) {
  Pose3 T = Pose3::Identity();
  T.translation() = p;
  return T;
}

}  // namespace

TEST(SimLidar, StaticRangesRingsAndTimesMatchGeometry) {
  World w;
  buildRoom(w);
  const LidarOptions o = noiseless();
  LidarSimulator lidar(o, at(Vec3(0, 0, 0.4)), 1);
  const Vec3 base(0.7, -0.3, 0.6);
  const LidarScan scan = lidar.scan(w, [&](double) { return at(base); }, 2.0);
  EXPECT_DOUBLE_EQ(scan.stamp, 2.0);
  EXPECT_DOUBLE_EQ(scan.sweep_duration, 0.1);
  ASSERT_EQ(scan.points.size(), static_cast<std::size_t>(o.columns * o.rings));  // closed room: every ray returns
  const Vec3 origin = base + Vec3(0, 0, 0.4);
  const double col_dt = 0.1 / o.columns;
  std::size_t k = 0;
  for (int j = 0; j < o.columns; ++j) {
    for (int i = 0; i < o.rings; ++i, ++k) {
      const LidarPoint& p = scan.points[k];
      const Vec3 v(p.x, p.y, p.z);
      ASSERT_EQ(p.ring, i);
      const double el = std::atan2(v.z(), v.head<2>().norm());
      EXPECT_NEAR(el, lidar.ringElevation(i), 1e-5);
      double az = std::atan2(v.y(), v.x());
      if (az < -1e-9) az += 2 * M_PI;
      EXPECT_NEAR(az, 2 * M_PI * j / o.columns, 1e-5);
      EXPECT_NEAR(p.time, j * col_dt + i * o.ring_firing_interval, 1e-7);
      const Vec3 d = v.normalized();
      EXPECT_NEAR(v.norm(), analyticRange(origin, d), 1e-5);  // float storage of x y z
    }
  }
  // Ring elevations of a VLP-16: -15 .. +15 degrees in 2 degree steps.
  EXPECT_NEAR(lidar.ringElevation(0) * 180 / M_PI, -15.0, 1e-12);
  EXPECT_NEAR(lidar.ringElevation(15) * 180 / M_PI, 15.0, 1e-12);
  EXPECT_NEAR(lidar.ringElevation(8) * 180 / M_PI, 1.0, 1e-12);
}

TEST(SimLidar, RayCastMatchesAnalyticToMicrometres) {
  World w;
  buildRoom(w);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N;
  for (int k = 0; k < 2000; ++k) {
    Ray r;
    r.o = Vec3(0.3, 0.2, 1.1);
    r.d = Vec3(N(rng), N(rng), N(rng)).normalized();
    Hit h;
    ASSERT_TRUE(w.raycast(r, 0.0, 100.0, 0.0, h));
    EXPECT_NEAR(h.t, analyticRange(r.o, r.d), 1e-9);
  }
}

TEST(SimLidar, MotionDistortionMatchesPerColumnPoses) {
  World w;
  buildRoom(w);
  LidarOptions o = noiseless();
  o.ring_firing_interval = 0.0;
  const Vec3 v(1.5, 0.5, 0.0);  // [m/s]
  const double t0 = 1.0;
  auto moving = [&](double t) { return at(Vec3(-1, 0, 1) + (t - t0) * v); };
  LidarSimulator lidar(o, Pose3::Identity(), 1);
  const LidarScan m = lidar.scan(w, moving, t0);
  LidarSimulator lidar_static(o, Pose3::Identity(), 1);
  const LidarScan s = lidar_static.scan(w, [&](double) { return moving(t0); }, t0);
  ASSERT_EQ(m.points.size(), s.points.size());
  double max_diff = 0.0;
  for (std::size_t k = 0; k < m.points.size(); ++k) {
    const LidarPoint& p = m.points[k];
    // Expressed in the sweep-start frame: origin moved by v * time, ray direction unchanged.
    const Vec3 o_k = v * p.time;
    const Vec3 q = Vec3(p.x, p.y, p.z) - o_k;
    const Vec3 world_origin = Vec3(-1, 0, 1) + o_k;
    EXPECT_NEAR(q.norm(), analyticRange(world_origin, q.normalized()), 2e-5);
    const Vec3 ps(s.points[k].x, s.points[k].y, s.points[k].z);
    max_diff = std::max(max_diff, (Vec3(p.x, p.y, p.z) - ps).norm());
  }
  // Early columns agree with the static cast, late ones differ by up to ~|v| * 0.1 s.
  EXPECT_LT((Vec3(m.points[0].x, m.points[0].y, m.points[0].z) -
             Vec3(s.points[0].x, s.points[0].y, s.points[0].z)).norm(), 1e-5);
  EXPECT_GT(max_diff, 0.05);
  EXPECT_LT(max_diff, v.norm() * 0.1 * 3.0);

  // Without distortion the moving sensor gives the static cast.
  o.motion_distortion = false;
  LidarSimulator nodist(o, Pose3::Identity(), 1);
  const LidarScan n = nodist.scan(w, moving, t0);
  ASSERT_EQ(n.points.size(), s.points.size());
  for (std::size_t k = 0; k < n.points.size(); k += 97) EXPECT_FLOAT_EQ(n.points[k].x, s.points[k].x);
}

TEST(SimLidar, FogCutsRangesAndAddsNearReturns) {
  World w;
  buildRoom(w);
  LidarSimulator lidar(noiseless(), Pose3::Identity(), 5);
  LidarEffects fog;
  fog.fog_visibility = 2.5;
  const LidarScan s = lidar.scan(w, [](double) { return at(Vec3(0, 0, 1.5)); }, 0.0, fog);
  ASSERT_FALSE(s.points.empty());
  int near_spurious = 0;
  for (const LidarPoint& p : s.points) {
    const Vec3 v(p.x, p.y, p.z);
    EXPECT_LE(v.norm(), 2.5 + 1e-4);
    if (std::abs(v.norm() - analyticRange(Vec3(0, 0, 1.5), v.normalized())) > 0.05) ++near_spurious;
  }
  EXPECT_GT(near_spurious, 100);
  // Clear weather sees the far walls (4.9 m).
  LidarSimulator clear(noiseless(), Pose3::Identity(), 5);
  const LidarScan c = clear.scan(w, [](double) { return at(Vec3(0, 0, 1.5)); }, 0.0);
  double max_r = 0;
  for (const LidarPoint& p : c.points) max_r = std::max(max_r, Vec3(p.x, p.y, p.z).norm());
  EXPECT_GT(max_r, 4.9);
  EXPECT_GT(c.points.size(), s.points.size());
}

TEST(SimLidar, IntensityFollowsReflectivityAndIncidence) {
  World w;
  buildRoom(w, 0.8);
  LidarOptions o = noiseless();
  o.rings = 1;
  o.min_elevation_deg = o.max_elevation_deg = 0.0;
  LidarSimulator lidar(o, Pose3::Identity(), 1);
  const LidarScan s = lidar.scan(w, [](double) { return at(Vec3(0, 0, 1.0)); }, 0.0);
  ASSERT_EQ(s.points.size(), static_cast<std::size_t>(o.columns));
  // Column 0 hits the x = +5 wall head-on: 255 * 0.8 * (0.25 + 0.75).
  EXPECT_NEAR(s.points[0].intensity, 255.0 * 0.8, 1e-3);
  // 30 degrees of azimuth: still the x = +5 wall (y = 5 tan 30 < 4), incidence 30 degrees.
  const int j30 = o.columns / 12;  // 30 degrees
  EXPECT_NEAR(s.points[j30].intensity, 255.0 * 0.8 * (0.25 + 0.75 * std::cos(M_PI / 6)), 1e-2);
}

TEST(SimLidar, NoiseHasConfiguredSigmaAndBadPosesAreSkipped) {
  World w;
  buildRoom(w);
  LidarOptions o = noiseless();
  o.range_noise = 0.02;
  LidarSimulator lidar(o, Pose3::Identity(), 9);
  const Vec3 c(0, 0, 1.5);
  const LidarScan s = lidar.scan(w, [&](double) { return at(c); }, 0.0);
  double sq = 0;
  for (const LidarPoint& p : s.points) {
    const Vec3 v(p.x, p.y, p.z);
    sq += std::pow(v.norm() - analyticRange(c, v.normalized()), 2);
  }
  EXPECT_NEAR(std::sqrt(sq / s.points.size()), 0.02, 0.001);
  // NaN poses: no crash, no points.
  const LidarScan bad = lidar.scan(w, [](double) { return at(Vec3(std::nan(""), 0, 0)); }, 0.0);
  EXPECT_TRUE(bad.points.empty());
  // Empty world: no returns.
  World empty;
  empty.finalize();
  EXPECT_TRUE(lidar.scan(empty, [&](double) { return at(c); }, 0.0).points.empty());
}
