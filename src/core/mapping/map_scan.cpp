#include "dynamic_fusion_slam/core/mapping/map_scan.h"

#include <algorithm>
#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

namespace {
bool finitePoint(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}
}  // namespace

Pose3 interpolatePose(const Pose3& a, const Pose3& b, double s) {
  s = std::min(1.0, std::max(0.0, s));
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  Pose3 T = Pose3::Identity();
  T.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  T.translation() = (1.0 - s) * a.translation() + s * b.translation();
  return T;
}

MapScan makeMapScan(const std::vector<Eigen::Vector3f>& points_sensor, const Pose3& T_map_sensor) {
  return makeDeskewedMapScan(points_sensor, {}, T_map_sensor, T_map_sensor, 0.0);
}

MapScan makeDeskewedMapScan(const std::vector<Eigen::Vector3f>& points_sensor,
                            const std::vector<float>& times, const Pose3& T_start,
                            const Pose3& T_end, double duration) {
  MapScan out;
  out.input_points = points_sensor.size();
  const bool deskew = times.size() == points_sensor.size() && std::isfinite(duration) &&
                      duration > 0.0 && T_end.matrix().allFinite();
  if (!T_start.matrix().allFinite()) {
    out.non_finite = points_sensor.size();
    out.origin = Eigen::Vector3d::Constant(std::nan(""));
    return out;
  }
  out.origin = deskew ? Eigen::Vector3d(interpolatePose(T_start, T_end, 0.5).translation())
                      : Eigen::Vector3d(T_start.translation());
  out.points.reserve(points_sensor.size());
  const Eigen::Isometry3f Ts = T_start.cast<float>();
  // Interpolating per point is exact but costly; 64 pose steps over a sweep are < 2 mm apart
  // at robot speeds, so the poses are tabulated.
  constexpr int kSteps = 64;
  std::vector<Eigen::Isometry3f> table;
  if (deskew) {
    table.reserve(kSteps + 1);
    for (int k = 0; k <= kSteps; ++k)
      table.push_back(interpolatePose(T_start, T_end, static_cast<double>(k) / kSteps).cast<float>());
  }
  for (std::size_t i = 0; i < points_sensor.size(); ++i) {
    const Eigen::Vector3f& p = points_sensor[i];
    if (!finitePoint(p)) {
      ++out.non_finite;
      continue;
    }
    if (!deskew) {
      out.points.push_back(Ts * p);
      continue;
    }
    float s = std::isfinite(times[i]) ? static_cast<float>(times[i] / duration) : 0.f;
    s = std::min(1.f, std::max(0.f, s));
    const int k = static_cast<int>(std::lround(s * kSteps));
    out.points.push_back(table[static_cast<std::size_t>(k)] * p);
  }
  return out;
}

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
