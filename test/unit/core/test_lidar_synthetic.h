/**
 * @file test_lidar_synthetic.h
 * @brief Test-only synthetic LiDAR: ray casting of a spinning multi-beam sensor into a world
 * of axis-aligned boxes (rooms the sensor is inside, solids it sees from outside), with the
 * sensor moving during the sweep. Shared by the test_lidar_* tests and bench_lidar.
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_types.h"
#include "dynamic_fusion_slam/core/types.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace dfs_test {

using dynamic_fusion_slam::core::Pose3;
using dynamic_fusion_slam::core::Vec3;
namespace dl = dynamic_fusion_slam::core::lidar;

struct Box {
  Vec3 lo, hi;
  bool room = false;  ///< true: the sensor is inside and sees its inner faces
};

struct World {
  std::vector<Box> boxes;
  /// Distance along unit @p d from @p o to the nearest surface, +inf if none.
  double cast(const Vec3& o, const Vec3& d) const {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& b : boxes) {
      double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d(a)) < 1e-12) {
          if (o(a) < b.lo(a) || o(a) > b.hi(a)) { t0 = 1; t1 = 0; }
          continue;
        }
        double u = (b.lo(a) - o(a)) / d(a), v = (b.hi(a) - o(a)) / d(a);
        if (u > v) std::swap(u, v);
        t0 = std::max(t0, u);
        t1 = std::min(t1, v);
      }
      if (t0 > t1) continue;
      const double t = b.room ? (t0 < 0 && t1 > 0 ? t1 : std::numeric_limits<double>::infinity())
                              : (t0 > 0 ? t0 : std::numeric_limits<double>::infinity());
      best = std::min(best, t);
    }
    return best;
  }
};

/// 20 x 12 x 4 m room with pillars and a table: everything constrained, corners and planes.
inline World roomWorld() {
  World w;
  w.boxes.push_back({Vec3(-10, -6, -1.5), Vec3(10, 6, 2.5), true});
  w.boxes.push_back({Vec3(3, 2, -1.5), Vec3(3.6, 2.6, 2.5), false});
  w.boxes.push_back({Vec3(-4, -3, -1.5), Vec3(-3.4, -2.4, 2.5), false});
  w.boxes.push_back({Vec3(5, -4, -1.5), Vec3(5.5, -3.5, 2.5), false});
  w.boxes.push_back({Vec3(-6, 3, -1.5), Vec3(-5.2, 3.8, 2.5), false});
  w.boxes.push_back({Vec3(1, -2, -1.5), Vec3(2, -1.2, -0.7), false});
  return w;
}

/// Corridor along x: walls at y = +-1.5, floor z = -1.2, ceiling z = 1.8, ends 1 km away.
inline World corridorWorld() {
  World w;
  w.boxes.push_back({Vec3(-1000, -1.5, -1.2), Vec3(1000, 1.5, 1.8), true});
  return w;
}

struct SensorModel {
  int rings = 16;
  double fov_min_deg = -15, fov_max_deg = 15;
  int columns = 1800;
  double period = 0.1;
  double max_range = 80;
  double noise = 0.0;      ///< range noise sigma [m]
  unsigned seed = 1;
};

/// Pose of the LiDAR in the world at time offset tau [s] within the sweep.
using Trajectory = std::function<Pose3(double tau)>;

/**
 * One sweep: column c at time tau = c / columns * period, azimuth decreasing (clockwise),
 * points in the LiDAR frame at their own time. Misses and far hits give NaN points.
 * @p truth_world (optional) receives the world hit point of every point (NaN for misses).
 */
inline dl::LidarSweep simulateSweep(const World& w, const SensorModel& s, const Trajectory& traj, double stamp,
                                    std::vector<Vec3>* truth_world = nullptr) {
  dl::LidarSweep sw;
  sw.stamp = stamp;
  sw.has_ring = sw.has_time = true;
  sw.points.reserve(static_cast<std::size_t>(s.rings * s.columns));
  if (truth_world) truth_world->clear();
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int c = 0; c < s.columns; ++c) {
    const double tau = s.period * c / s.columns;
    const Pose3 T = traj(tau);
    const double az = -2.0 * M_PI * c / s.columns;
    for (int r = 0; r < s.rings; ++r) {
      const double el = (s.fov_min_deg + (s.fov_max_deg - s.fov_min_deg) * r / std::max(1, s.rings - 1)) * M_PI / 180.0;
      const Vec3 dl_(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const Vec3 dw = T.linear() * dl_;
      double range = w.cast(T.translation(), dw);
      dl::LidarPoint p;
      p.ring = static_cast<std::uint16_t>(r);
      p.time = static_cast<float>(tau);
      Vec3 hit = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
      if (range < s.max_range) {
        hit = T.translation() + range * dw;
        if (s.noise > 0) range += s.noise * nd(rng);
        const Vec3 q = range * dl_;
        p.x = static_cast<float>(q.x());
        p.y = static_cast<float>(q.y());
        p.z = static_cast<float>(q.z());
        p.intensity = 50.f;
      } else {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
      }
      sw.points.push_back(p);
      if (truth_world) truth_world->push_back(hit);
    }
  }
  return sw;
}

/// A static pose as a trajectory.
inline Trajectory staticPose(const Pose3& T) {
  return [T](double) { return T; };
}

inline Pose3 makePose(double x, double y, double z, double yaw, double pitch = 0.0, double roll = 0.0) {
  Pose3 T = Pose3::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                Eigen::AngleAxisd(roll, Vec3::UnitX()))
                   .toRotationMatrix();
  T.translation() = Vec3(x, y, z);
  return T;
}

/// Reads a KITTI .bin (float32 x y z intensity) into a sweep without ring/time fields.
inline bool readKittiBin(const std::string& path, dl::LidarSweep* sw, double stamp = 0.0) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  sw->points.clear();
  sw->stamp = stamp;
  sw->has_ring = sw->has_time = false;
  float v[4];
  while (f.read(reinterpret_cast<char*>(v), sizeof(v))) {
    dl::LidarPoint p;
    p.x = v[0];
    p.y = v[1];
    p.z = v[2];
    p.intensity = v[3];
    sw->points.push_back(p);
  }
  return !sw->points.empty();
}

}  // namespace dfs_test
