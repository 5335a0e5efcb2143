#include "dynamic_fusion_slam/core/sim/lidar_simulator.h"

#include <algorithm>
#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

LidarSimulator::LidarSimulator(const LidarOptions& options, const Pose3& T_base_lidar, std::uint64_t seed)
    : options_(options), T_base_lidar_(T_base_lidar), rng_(seed) {
  for (int i = 0; i < options_.rings; ++i) {
    const double el = ringElevation(i);
    ring_dirs_.emplace_back(std::cos(el), 0.0, std::sin(el));
  }
}

double LidarSimulator::ringElevation(int ring) const {
  const double lo = options_.min_elevation_deg * M_PI / 180.0, hi = options_.max_elevation_deg * M_PI / 180.0;
  if (options_.rings <= 1) return 0.5 * (lo + hi);
  return lo + ring * (hi - lo) / (options_.rings - 1);
}

double LidarSimulator::columnAzimuth(int column) const { return 2.0 * M_PI * column / options_.columns; }

LidarScan LidarSimulator::scan(const World& world, const SimTrajectory& trajectory, double t_start,
                               const LidarEffects& effects) {
  return scan(world, [&trajectory](double t) { return trajectory.pose(t); }, t_start, effects);
}

LidarScan LidarSimulator::scan(const World& world, const std::function<Pose3(double)>& pose_at, double t_start,
                               const LidarEffects& effects) {
  LidarScan out;
  out.stamp = t_start;
  out.sweep_duration = 1.0 / options_.rate;
  const int cols = options_.columns, rings = options_.rings;
  out.points.reserve(static_cast<std::size_t>(cols) * rings);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const Pose3 T_w_l0 = pose_at(t_start) * T_base_lidar_;
  const bool fog = effects.fog_visibility > 0.0;
  const double max_range = fog ? std::min(options_.max_range, effects.fog_visibility) : options_.max_range;
  const double col_dt = 1.0 / (options_.rate * cols);
  Pose3 T_w_l = T_w_l0, T_w_l_next = T_w_l0;
  if (options_.motion_distortion) T_w_l_next = pose_at(t_start) * T_base_lidar_;
  Hit hit;
  for (int j = 0; j < cols; ++j) {
    const double tc = j * col_dt;
    if (options_.motion_distortion) {
      T_w_l = T_w_l_next;
      T_w_l_next = pose_at(t_start + tc + col_dt) * T_base_lidar_;
    }
    // A bad pose costs its column, never the sweep.
    if (!T_w_l.matrix().allFinite() || !T_w_l_next.matrix().allFinite()) continue;
    const Eigen::Quaterniond q0(T_w_l.linear()), q1(T_w_l_next.linear());
    const double az = columnAzimuth(j);
    const double ca = std::cos(az), sa = std::sin(az);
    for (int i = 0; i < rings; ++i) {
      const double dt_ring = i * options_.ring_firing_interval;
      const Vec3 d_l(ring_dirs_[i].x() * ca, ring_dirs_[i].x() * sa, ring_dirs_[i].z());
      // Sensor pose at the firing time: interpolate between this and the next column.
      Pose3 T = T_w_l;
      if (options_.motion_distortion && dt_ring > 0.0) {
        const double s = dt_ring / col_dt;
        T.linear() = q0.slerp(s, q1).toRotationMatrix();
        T.translation() = (1.0 - s) * T_w_l.translation() + s * T_w_l_next.translation();
      }
      Ray ray;
      ray.o = T.translation();
      ray.d = T.linear() * d_l;
      double range = -1.0;
      double intensity = 0.0;
      if (world.raycast(ray, options_.min_range * 0.5, options_.max_range, t_start + tc + dt_ring, hit)) {
        range = hit.t + options_.range_noise * effects.noise_scale * N(rng_);
        const double refl = hit.material >= 0 ? world.materials()[hit.material].reflectivity : 0.5;
        const double cosi = std::abs(hit.normal.dot(ray.d));
        intensity = 255.0 * refl * (0.25 + 0.75 * cosi);
      }
      if (fog) {
        // Spurious near returns from droplets (probability grows as visibility drops).
        const double p_spur = std::min(0.6, 3.0 / effects.fog_visibility);
        if (U(rng_) < p_spur) {
          range = options_.min_range + U(rng_) * std::min(3.0, effects.fog_visibility);
          intensity = 5.0 + 10.0 * U(rng_);
        }
      }
      if (!(range >= options_.min_range && range <= max_range)) continue;
      intensity += options_.intensity_noise * N(rng_);
      // Like a raw driver: the return in the sensor frame at its own firing time (the frame
      // the ray was cast from), so the sweep carries the motion distortion deskew removes.
      const Vec3 p = range * d_l;
      LidarPoint lp;
      lp.x = static_cast<float>(p.x());
      lp.y = static_cast<float>(p.y());
      lp.z = static_cast<float>(p.z());
      lp.intensity = static_cast<float>(std::max(0.0, std::min(255.0, intensity)));
      lp.ring = static_cast<std::uint16_t>(i);
      lp.time = static_cast<float>(tc + dt_ring);
      out.points.push_back(lp);
    }
  }
  return out;
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
