// LiDAR ray caster against analytic ranges in a box room, ring geometry, per-point times,
// motion distortion (each return in the sensor frame at its firing time; deskew with the true
// motion restores the walls), fog, intensity, and bad poses.
#include "dynamic_fusion_slam/core/sim/lidar_simulator.h"

#include "dynamic_fusion_slam/core/lidar/deskew.h"
#include "dynamic_fusion_slam/core/lidar/preprocessing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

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

/// Moving while turning: world translation linear in time, yaw at a constant rate, so the
/// motion over a sweep is a constant twist (exactly what SweepMotion::constantVelocity models).
struct Motion {
  Vec3 p0{-1.0, 0.5, 1.0};
  Vec3 v{1.5, 0.5, 0.0};  ///< [m/s] in the world
  double yaw_rate = 0.8;  ///< [rad/s]
  double t0 = 1.0;
  Pose3 operator()(double t) const {
    Pose3 T = at(p0 + (t - t0) * v);
    T.linear() = Eigen::AngleAxisd(yaw_rate * (t - t0), Vec3::UnitZ()).toRotationMatrix();
    return T;
  }
};

/// Distance of a world point to the nearest face of the room (inside or outside it).
double surfaceDistance(const Vec3& q) {
  const Vec3 lo(-kX, -kY, 0), hi(kX, kY, kZ);
  const Vec3 out = (lo - q).cwiseMax(q - hi).cwiseMax(0.0);
  if (out.norm() > 0.0) return out.norm();
  return std::min((q - lo).minCoeff(), (hi - q).minCoeff());
}

lidar::LidarSweep toSweep(const LidarScan& s) {
  lidar::LidarSweep sw;
  sw.stamp = s.stamp;
  sw.has_ring = sw.has_time = true;
  for (const LidarPoint& p : s.points) {
    lidar::LidarPoint q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.intensity = p.intensity;
    q.ring = p.ring;
    q.time = p.time;
    sw.points.push_back(q);
  }
  return sw;
}

/// RMS and max surface distance of an organised scan whose points are in the frame T_w.
void surfaceError(const lidar::OrganizedScan& scan, const Pose3& T_w, double* rms, double* max) {
  double sq = 0.0;
  std::size_t n = 0;
  *max = 0.0;
  for (const auto& ring : scan.rings) {
    for (const lidar::ScanPoint& p : ring) {
      const double e = surfaceDistance(T_w * Vec3(p.x, p.y, p.z));
      sq += e * e;
      *max = std::max(*max, e);
      ++n;
    }
  }
  *rms = n > 0 ? std::sqrt(sq / n) : 0.0;
}

TEST(SimLidar, EachReturnIsInTheSensorFrameAtItsFiringTime) {
  World w;
  buildRoom(w);
  const LidarOptions o = noiseless();  // default ring_firing_interval: rings fire apart
  const Motion motion;
  const Pose3 T_base_lidar = at(Vec3(0.1, 0.0, 0.3));
  LidarSimulator lidar(o, T_base_lidar, 1);
  const LidarScan m = lidar.scan(w, motion, motion.t0);
  ASSERT_EQ(m.points.size(), static_cast<std::size_t>(o.columns * o.rings));
  for (std::size_t k = 0; k < m.points.size(); k += 7) {
    const LidarPoint& p = m.points[k];
    // The physical check: cast from the pose at the point's own time, seen from that pose.
    const Pose3 T_w_l = motion(motion.t0 + p.time) * T_base_lidar;
    const Vec3 v(p.x, p.y, p.z);
    ASSERT_NEAR(v.norm(), analyticRange(T_w_l.translation(), T_w_l.linear() * v.normalized()), 2e-5);
    EXPECT_LT(surfaceDistance(T_w_l * v), 2e-5);
  }
  // Each ray keeps its nominal direction in the sensor frame, moving or not.
  const LidarOptions& oo = lidar.options();
  for (std::size_t k = 0; k < m.points.size(); k += 97) {
    const LidarPoint& p = m.points[k];
    const Vec3 v(p.x, p.y, p.z);
    EXPECT_NEAR(std::atan2(v.z(), v.head<2>().norm()), lidar.ringElevation(p.ring), 1e-5);
    double az = std::atan2(v.y(), v.x());
    if (az < -1e-9) az += 2 * M_PI;
    EXPECT_NEAR(az, lidar.columnAzimuth(static_cast<int>(k) / oo.rings), 1e-5);
  }

  // Without distortion the moving sensor gives the static cast from the start pose.
  LidarOptions nd = o;
  nd.motion_distortion = false;
  LidarSimulator nodist(nd, T_base_lidar, 1);
  LidarSimulator still(nd, T_base_lidar, 1);
  const LidarScan n = nodist.scan(w, motion, motion.t0);
  const LidarScan s = still.scan(w, [&](double) { return motion(motion.t0); }, motion.t0);
  ASSERT_EQ(n.points.size(), s.points.size());
  for (std::size_t k = 0; k < n.points.size(); k += 97) EXPECT_FLOAT_EQ(n.points[k].x, s.points[k].x);
}

TEST(SimLidar, DeskewWithTheTrueMotionRestoresTheSurfaces) {
  World w;
  buildRoom(w);
  LidarOptions o = noiseless();
  const Motion motion;
  LidarSimulator lidar(o, Pose3::Identity(), 1);
  const LidarScan m = lidar.scan(w, motion, motion.t0);
  lidar::PreprocessOptions pre;
  pre.clockwise = false;  // the simulator turns counter-clockwise
  lidar::OrganizedScan raw;
  lidar::PreprocessStats st;
  std::string why;
  ASSERT_TRUE(lidar::organizeSweep(toSweep(m), pre, &raw, &st, &why)) << why;
  ASSERT_FALSE(st.time_recovered);
  const double T = raw.duration;
  EXPECT_NEAR(T, 0.1 * (o.columns - 1) / o.columns + (o.rings - 1) * o.ring_firing_interval, 1e-6);
  const Pose3 T_w_start = motion(motion.t0), T_w_end = motion(motion.t0 + T);

  // Not deskewed (read as if measured at the end): off by up to |v| T + yaw_rate T r_max.
  double rms_raw, max_raw;
  surfaceError(raw, T_w_end, &rms_raw, &max_raw);
  std::printf("raw sweep: surface error rms %.4f m, max %.4f m\n", rms_raw, max_raw);
  const double travel = motion.v.norm() * T;  // 0.158 m
  EXPECT_GT(max_raw, 0.5 * travel);
  EXPECT_LT(max_raw, travel + motion.yaw_rate * T * std::hypot(2 * kX, 2 * kY));
  EXPECT_GT(rms_raw, 0.1 * travel);

  // Deskewed with the true motion over the sweep: back on the walls to float precision.
  lidar::OrganizedScan fixed = raw;
  lidar::deskewToEnd(&fixed, lidar::SweepMotion::constantVelocity(T_w_start.inverse() * T_w_end, T));
  double rms, max;
  surfaceError(fixed, T_w_end, &rms, &max);
  std::printf("deskewed (true motion): rms %.2e m, max %.2e m\n", rms, max);
  EXPECT_LT(max, 2e-4);

  // Same with the gyro: constant yaw rate samples, translation from the true motion.
  std::vector<ImuSample> imu;
  for (int k = 0; k <= 30; ++k) {
    ImuSample s;
    s.t = motion.t0 - 0.01 + 0.005 * k;
    s.gyro = Vec3(0, 0, motion.yaw_rate);
    s.accel = Vec3(0, 0, 9.81);
    imu.push_back(s);
  }
  lidar::SweepMotion gyro;
  ASSERT_TRUE(lidar::SweepMotion::fromImu(imu, motion.t0, T, Mat3::Identity(),
                                          (T_w_start.inverse() * T_w_end).translation(), &gyro));
  lidar::OrganizedScan by_imu = raw;
  lidar::deskewToEnd(&by_imu, gyro);
  surfaceError(by_imu, T_w_end, &rms, &max);
  std::printf("deskewed (gyro): rms %.2e m, max %.2e m\n", rms, max);
  EXPECT_LT(max, 1e-3);

  // With range noise the deskewed sweep is on the walls to within the noise; the raw one is not.
  o.range_noise = 0.02;
  LidarSimulator noisy(o, Pose3::Identity(), 4);
  lidar::OrganizedScan nraw;
  ASSERT_TRUE(lidar::organizeSweep(toSweep(noisy.scan(w, motion, motion.t0)), pre, &nraw, &st, &why));
  lidar::OrganizedScan nfixed = nraw;
  lidar::deskewToEnd(&nfixed, lidar::SweepMotion::constantVelocity(T_w_start.inverse() * T_w_end, T));
  surfaceError(nfixed, T_w_end, &rms, &max);
  surfaceError(nraw, T_w_end, &rms_raw, &max_raw);
  std::printf("range noise 0.02 m: deskewed rms %.4f m, raw rms %.4f m\n", rms, rms_raw);
  EXPECT_LT(rms, o.range_noise * 1.05);  // distance to the wall <= range error (incidence)
  EXPECT_GT(rms, o.range_noise * 0.5);
  EXPECT_GT(rms_raw, 2.0 * rms);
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
