// Geometry checks of a published map against the simulated world, shared by the map rostests
// (map_nodelet: ground-truth TF; map_fusion_chain: the fusion's TF).
#pragma once

#include "dynamic_fusion_slam/core/sim/world.h"

#include <dynamic_fusion_slam/SaveMap.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <Eigen/Core>

#include <cstddef>
#include <fstream>
#include <string>
#include <vector>

namespace dfs_map_test {

/// The x, y, z of every point of @p m.
inline std::vector<Eigen::Vector3d> cloudPoints(const sensor_msgs::PointCloud2& m) {
  std::vector<Eigen::Vector3d> out;
  sensor_msgs::PointCloud2ConstIterator<float> x(m, "x"), y(m, "y"), z(m, "z");
  for (; x != x.end(); ++x, ++y, ++z) out.emplace_back(*x, *y, *z);
  return out;
}

/// Share of @p pts (world frame, every @p stride-th) with a static surface of @p world within
/// @p radius along one of 26 ray directions (the moving objects left out).
inline double nearSurfaceShare(const dynamic_fusion_slam::core::sim::World& world,
                               const std::vector<Eigen::Vector3d>& pts, double radius, std::size_t stride = 1) {
  namespace sim = dynamic_fusion_slam::core::sim;
  std::vector<Eigen::Vector3d> dirs;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k)
        if (i || j || k) dirs.push_back(Eigen::Vector3d(i, j, k).normalized());
  std::size_t near = 0, n = 0;
  const double no_movers = -1e9;  // movers are not active at this time
  for (std::size_t p = 0; p < pts.size(); p += stride) {
    ++n;
    for (const auto& d : dirs) {
      sim::Ray r;
      r.o = pts[p];
      r.d = d;
      sim::Hit h;
      if (world.raycast(r, 0.0, radius, no_movers, h)) {
        ++near;
        break;
      }
    }
  }
  return n ? static_cast<double>(near) / n : 0.0;
}

/// The points of @p pts with z in (z_min, z_max): the wall-height part of a map.
inline std::vector<Eigen::Vector3d> heightBand(const std::vector<Eigen::Vector3d>& pts, double z_min, double z_max) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& v : pts)
    if (v.z() > z_min && v.z() < z_max) out.push_back(v);
  return out;
}

/// Calls /mapping/save_map with @p prefix and checks the four files are listed and exist and
/// that the .bt reads back at @p resolution with about @p voxels occupied leaves (+-20 %).
inline void expectSaveMapWrites(const std::string& prefix, double resolution, std::size_t voxels) {
  dynamic_fusion_slam::SaveMap srv;
  srv.request.path_prefix = prefix;
  ASSERT_TRUE(ros::service::waitForService("/mapping/save_map", 5000));
  ASSERT_TRUE(ros::service::call("/mapping/save_map", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  ASSERT_EQ(srv.response.files.size(), 4u);
  for (const char* suffix : {".bt", ".ot", "_grid.png", "_points.txt"}) {
    bool listed = false;
    for (const auto& f : srv.response.files) listed |= f == prefix + suffix;
    EXPECT_TRUE(listed) << suffix;
    EXPECT_TRUE(std::ifstream(prefix + suffix).good()) << prefix + suffix;
  }
  octomap::OcTree bt(prefix + ".bt");
  std::size_t occ = 0;
  for (auto it = bt.begin_leafs(); it != bt.end_leafs(); ++it) occ += bt.isNodeOccupied(*it);
  EXPECT_NEAR(bt.getResolution(), resolution, 1e-9);
  EXPECT_GT(occ, 0u);
  EXPECT_NEAR(static_cast<double>(occ), static_cast<double>(voxels), 0.2 * voxels);
}

}  // namespace dfs_map_test
