// A synthetic box room for the mapping tests: a sensor inside an axis-aligned room (floor,
// ceiling, four walls) casts rays on a ring x column grid; the exact hit of every ray on the
// room's inner faces is returned in the sensor frame together with T_map_sensor.
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <vector>

namespace dfs_test {

struct BoxRoom {
  Eigen::Vector3d min{-5.0, -4.0, 0.0};  ///< [m] map frame inner faces
  Eigen::Vector3d max{5.0, 4.0, 3.0};
};

struct SyntheticSweep {
  std::vector<Eigen::Vector3f> points_sensor;
  dynamic_fusion_slam::core::Pose3 T_map_sensor = dynamic_fusion_slam::core::Pose3::Identity();
};

/// Distance from @p o (inside the room) along unit @p d to the first inner face.
inline double rayToBox(const BoxRoom& room, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 1e-12) t = std::min(t, (room.max[a] - o[a]) / d[a]);
    if (d[a] < -1e-12) t = std::min(t, (room.min[a] - o[a]) / d[a]);
  }
  return t;
}

/// A sweep from a sensor at @p position (map frame) with heading @p yaw [rad]: @p rings beams
/// evenly in [min_elev, max_elev] degrees, @p columns azimuths over 360 degrees.
inline SyntheticSweep boxRoomSweep(const BoxRoom& room, const Eigen::Vector3d& position, double yaw,
                                   int rings = 16, int columns = 720, double min_elev_deg = -30.0,
                                   double max_elev_deg = 30.0) {
  SyntheticSweep s;
  s.T_map_sensor = Eigen::Translation3d(position) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix3d R = s.T_map_sensor.linear();
  for (int r = 0; r < rings; ++r) {
    const double el = (min_elev_deg + (max_elev_deg - min_elev_deg) * r / std::max(1, rings - 1)) *
                      M_PI / 180.0;
    for (int c = 0; c < columns; ++c) {
      const double az = 2.0 * M_PI * c / columns;
      const Eigen::Vector3d d_s(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double t = rayToBox(room, position, R * d_s);
      s.points_sensor.push_back((t * d_s).cast<float>());
    }
  }
  return s;
}

}  // namespace dfs_test
