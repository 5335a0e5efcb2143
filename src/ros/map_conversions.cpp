#include "dynamic_fusion_slam/ros/map_conversions.h"

#include <sensor_msgs/point_cloud2_iterator.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace dynamic_fusion_slam {
namespace conversions {

std_msgs::ColorRGBA heightColor(double z, double z_min, double z_max) {
  double s = z_max > z_min ? (z - z_min) / (z_max - z_min) : 0.5;
  s = std::isfinite(s) ? std::min(1.0, std::max(0.0, s)) : 0.5;
  // Hue from 240 deg (blue) down to 0 deg (red), full saturation and value.
  const double h = (1.0 - s) * 4.0;  // sextant position in [0, 4]
  const int i = std::min(3, static_cast<int>(std::floor(h)));
  const double f = h - i;
  double r = 0, g = 0, b = 0;
  switch (i) {
    case 0: r = 1; g = f; b = 0; break;        // red -> yellow
    case 1: r = 1 - f; g = 1; b = 0; break;    // yellow -> green
    case 2: r = 0; g = 1; b = f; break;        // green -> cyan
    default: r = 0; g = 1 - f; b = 1; break;   // cyan -> blue
  }
  std_msgs::ColorRGBA c;
  c.r = static_cast<float>(r);
  c.g = static_cast<float>(g);
  c.b = static_cast<float>(b);
  c.a = 1.f;
  return c;
}

visualization_msgs::MarkerArray toMarkerArray(const std::vector<core::mapping::OccupiedVoxel>& voxels,
                                              const std_msgs::Header& header, double z_min, double z_max) {
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.ns = "occupied";
  clear.id = 0;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  if (voxels.empty()) return out;
  if (!(z_max > z_min)) {
    z_min = z_max = voxels.front().center.z();
    for (const auto& v : voxels) {
      z_min = std::min(z_min, static_cast<double>(v.center.z()));
      z_max = std::max(z_max, static_cast<double>(v.center.z()));
    }
  }
  // One list per voxel size (rounded to a micrometre so float noise does not split lists).
  std::map<long, std::size_t> by_size;
  for (const auto& v : voxels) {
    const long key = std::lround(static_cast<double>(v.size) * 1e6);
    auto it = by_size.find(key);
    if (it == by_size.end()) {
      visualization_msgs::Marker m;
      m.header = header;
      m.ns = "occupied";
      m.id = static_cast<int>(by_size.size()) + 1;
      m.type = visualization_msgs::Marker::CUBE_LIST;
      m.action = visualization_msgs::Marker::ADD;
      m.pose.orientation.w = 1.0;
      m.scale.x = m.scale.y = m.scale.z = v.size;
      m.color.r = m.color.g = m.color.b = m.color.a = 1.f;
      out.markers.push_back(m);
      it = by_size.emplace(key, out.markers.size() - 1).first;
    }
    visualization_msgs::Marker& m = out.markers[it->second];
    geometry_msgs::Point p;
    p.x = v.center.x();
    p.y = v.center.y();
    p.z = v.center.z();
    m.points.push_back(p);
    m.colors.push_back(heightColor(v.center.z(), z_min, z_max));
  }
  return out;
}

void pointsToMsg(const std::vector<Eigen::Vector3f>& points, const std_msgs::Header& header,
                 sensor_msgs::PointCloud2* msg) {
  msg->header = header;
  sensor_msgs::PointCloud2Modifier mod(*msg);
  mod.setPointCloud2Fields(3, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1,
                           sensor_msgs::PointField::FLOAT32, "z", 1, sensor_msgs::PointField::FLOAT32);
  mod.resize(points.size());
  msg->height = 1;
  msg->width = static_cast<std::uint32_t>(points.size());
  msg->is_dense = true;
  msg->is_bigendian = false;
  sensor_msgs::PointCloud2Iterator<float> x(*msg, "x"), y(*msg, "y"), z(*msg, "z");
  for (const auto& p : points) {
    *x = p.x();
    *y = p.y();
    *z = p.z();
    ++x;
    ++y;
    ++z;
  }
}

void voxelsToMsg(const std::vector<core::mapping::OccupiedVoxel>& voxels, const std_msgs::Header& header,
                 sensor_msgs::PointCloud2* msg) {
  std::vector<Eigen::Vector3f> c;
  c.reserve(voxels.size());
  for (const auto& v : voxels) c.push_back(v.center);
  pointsToMsg(c, header, msg);
}

void gridToMsg(const core::mapping::OccupancyArray& grid, const std_msgs::Header& header,
               nav_msgs::OccupancyGrid* msg, double z) {
  msg->header = header;
  msg->info.map_load_time = header.stamp;
  msg->info.resolution = static_cast<float>(grid.resolution);
  msg->info.width = static_cast<std::uint32_t>(std::max(0, grid.width));
  msg->info.height = static_cast<std::uint32_t>(std::max(0, grid.height));
  msg->info.origin.position.x = grid.origin_x;
  msg->info.origin.position.y = grid.origin_y;
  msg->info.origin.position.z = z;
  msg->info.origin.orientation.x = msg->info.origin.orientation.y = msg->info.origin.orientation.z = 0.0;
  msg->info.origin.orientation.w = 1.0;
  msg->data.assign(grid.data.begin(), grid.data.end());
}

}  // namespace conversions
}  // namespace dynamic_fusion_slam
