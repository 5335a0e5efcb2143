#include "dynamic_fusion_slam/core/pipeline/sim_lidar.h"

#include <algorithm>

namespace dynamic_fusion_slam {
namespace core {

lidar::LidarSweep sweepFromSim(const sim::LidarScan& scan, double epoch) {
  lidar::LidarSweep s;
  s.stamp = scan.stamp + epoch;
  s.has_ring = true;
  s.has_time = true;
  s.points.resize(scan.points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const sim::LidarPoint& p = scan.points[i];
    lidar::LidarPoint& q = s.points[i];
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.intensity = p.intensity;
    q.ring = p.ring;
    q.time = p.time;
  }
  return s;
}

lidar::LidarOdometryOptions simLidarOptions(const sim::LidarOptions& lidar,
                                            lidar::LidarOdometryOptions base) {
  base.preprocess.num_rings = lidar.rings;
  base.preprocess.vertical_fov_min_deg = lidar.min_elevation_deg;
  base.preprocess.vertical_fov_max_deg = lidar.max_elevation_deg;
  base.preprocess.min_range = std::max(base.preprocess.min_range, lidar.min_range);
  base.preprocess.max_range = lidar.max_range;
  base.preprocess.sweep_period = 1.0 / lidar.rate;
  base.preprocess.max_sweep_duration = 2.5 / lidar.rate;
  base.preprocess.clockwise = false;  // azimuth 2*pi*j/columns, counter-clockwise
  return base;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
