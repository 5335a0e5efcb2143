// Drives the map nodelet while the simulated bag plays: broadcasts map -> base_link from the
// bag's /ground_truth (the fusion's role), then checks the four map topics, the geometry of
// the occupied voxels and map points against the simulated world (rays cast from each voxel
// centre must meet a static surface nearby), the grid (occupied walls, free cells where the
// robot drove), ~save_map (four files, the .bt read back by OctoMap) and the diagnostics keys
// of bad clouds.
#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "map_surface_check.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_fusion_slam/SaveMap.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <vector>

namespace {

namespace sim = dynamic_fusion_slam::core::sim;

struct Listener {
  void gt(const nav_msgs::Odometry::ConstPtr& m) {
    geometry_msgs::TransformStamped t;
    t.header = m->header;  // map
    t.child_frame_id = m->child_frame_id;  // base_link
    t.transform.translation.x = m->pose.pose.position.x;
    t.transform.translation.y = m->pose.pose.position.y;
    t.transform.translation.z = m->pose.pose.position.z;
    t.transform.rotation = m->pose.pose.orientation;
    tf.sendTransform(t);
    std::lock_guard<std::mutex> lock(mutex);
    if (first_gt.isZero()) first_gt = m->header.stamp;
    last_gt = m->header.stamp;
    if (path.empty() || std::hypot(m->pose.pose.position.x - path.back().x(),
                                   m->pose.pose.position.y - path.back().y()) > 0.2)
      path.emplace_back(m->pose.pose.position.x, m->pose.pose.position.y);
  }
  void markers(const visualization_msgs::MarkerArray::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    last_markers = m;
  }
  void voxels(const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    last_voxels = m;
  }
  void points(const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    last_points = m;
  }
  void grid(const nav_msgs::OccupancyGrid::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    last_grid = m;
  }
  void diag(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& s : msg->status) {
      if (s.name.find("map") == std::string::npos || s.name.find("mapping") == std::string::npos) continue;
      for (const auto& kv : s.values) keys[kv.key] = kv.value;
    }
  }
  tf2_ros::TransformBroadcaster tf;
  std::mutex mutex;
  ros::Time first_gt, last_gt;
  std::vector<Eigen::Vector2d> path;
  visualization_msgs::MarkerArray::ConstPtr last_markers;
  sensor_msgs::PointCloud2::ConstPtr last_voxels, last_points;
  nav_msgs::OccupancyGrid::ConstPtr last_grid;
  std::map<std::string, std::string> keys;
};

using dfs_map_test::cloudPoints;
using dfs_map_test::nearSurfaceShare;

long key(const std::map<std::string, std::string>& k, const std::string& name) {
  auto it = k.find(name);
  return it == k.end() ? -1 : std::atol(it->second.c_str());
}

TEST(MapNodelet, MapsFromTheBagSavedAndBadInputDiagnosed) {
  ros::NodeHandle nh, pnh("~");
  double bag_seconds = 6.0;
  std::string scenario, prefix;
  pnh.getParam("bag_seconds", bag_seconds);
  ASSERT_TRUE(pnh.getParam("scenario", scenario));
  ASSERT_TRUE(pnh.getParam("save_prefix", prefix));
  Listener l;
  ros::Subscriber gs = nh.subscribe("/ground_truth", 500, &Listener::gt, &l);
  ros::Subscriber ms = nh.subscribe("/map/octomap_markers", 2, &Listener::markers, &l);
  ros::Subscriber vs = nh.subscribe("/map/octomap_cloud", 2, &Listener::voxels, &l);
  ros::Subscriber ps = nh.subscribe("/map/points", 2, &Listener::points, &l);
  ros::Subscriber gr = nh.subscribe("/map/grid", 2, &Listener::grid, &l);
  ros::Subscriber ds = nh.subscribe("/diagnostics", 100, &Listener::diag, &l);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // The world the bag was simulated in (same scenario and duration as the bag).
  sim::ScenarioOptions sc = sim::loadScenario(scenario);
  sc.duration = bag_seconds;
  sim::Simulator simulator(sc);
  const sim::World& world = simulator.world();

  // Wait for the bag to finish and the maps of its last part to be published.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(120.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::WallDuration(0.2).sleep();
    std::lock_guard<std::mutex> lock(l.mutex);
    const bool played = !l.first_gt.isZero() && (l.last_gt - l.first_gt).toSec() > bag_seconds - 0.3;
    if (played && l.last_markers && l.last_voxels && l.last_points && l.last_grid &&
        (l.last_gt - l.last_grid->header.stamp).toSec() < 1.5)
      break;
  }
  ros::WallDuration(2.5).sleep();  // the last publication (period 1 s of sim time, or none)

  std::unique_lock<std::mutex> lock(l.mutex);
  ASSERT_TRUE(l.last_markers) << "no map/octomap_markers";
  ASSERT_TRUE(l.last_voxels) << "no map/octomap_cloud";
  ASSERT_TRUE(l.last_points) << "no map/points";
  ASSERT_TRUE(l.last_grid) << "no map/grid";
  EXPECT_EQ(l.last_voxels->header.frame_id, "map");
  EXPECT_EQ(l.last_points->header.frame_id, "map");
  EXPECT_EQ(l.last_grid->header.frame_id, "map");

  // Markers: DELETEALL then CUBE_LISTs with a colour per cube, as many cubes as voxels.
  ASSERT_GE(l.last_markers->markers.size(), 2u);
  EXPECT_EQ(l.last_markers->markers[0].action, visualization_msgs::Marker::DELETEALL);
  std::size_t cubes = 0;
  for (std::size_t i = 1; i < l.last_markers->markers.size(); ++i) {
    const auto& m = l.last_markers->markers[i];
    EXPECT_EQ(m.type, visualization_msgs::Marker::CUBE_LIST);
    EXPECT_EQ(m.colors.size(), m.points.size());
    cubes += m.points.size();
  }
  const std::vector<Eigen::Vector3d> vox = cloudPoints(*l.last_voxels);
  EXPECT_EQ(cubes, vox.size());

  // Occupied voxels lie on the hall's static surfaces (walls, floor, ceiling, pillars, racks):
  // within 1.5 voxels (resolution 0.15 m) plus the pose/range noise.
  ASSERT_GT(vox.size(), 2000u) << "implausibly few occupied voxels";
  EXPECT_LT(vox.size(), 400000u);
  const double vox_share = nearSurfaceShare(world, vox, 0.3);
  const std::vector<Eigen::Vector3d> pts = cloudPoints(*l.last_points);
  ASSERT_GT(pts.size(), 2000u);
  const double pts_share = nearSurfaceShare(world, pts, 0.2, 7);
  EXPECT_GT(vox_share, 0.9) << "occupied voxels off the world's surfaces";
  // The same for the voxels at wall height only (floor and ceiling excluded), so that a
  // misplaced map cannot pass on its floor alone.
  const std::vector<Eigen::Vector3d> walls = dfs_map_test::heightBand(vox, 0.5, 2.0);
  ASSERT_GT(walls.size(), 500u);
  const double wall_share = nearSurfaceShare(world, walls, 0.3);
  EXPECT_GT(wall_share, 0.9) << "wall-height voxels off the world's surfaces";
  // Negative control: the same voxels misplaced by 0.8 m fail the check.
  std::vector<Eigen::Vector3d> shifted = walls;
  for (auto& v : shifted) v += Eigen::Vector3d(0.8, 0.8, 0.0);
  const double shifted_share = nearSurfaceShare(world, shifted, 0.3);
  EXPECT_LT(shifted_share, 0.6) << "the surface check does not discriminate";
  EXPECT_GT(pts_share, 0.9) << "map points off the world's surfaces";

  // Grid: walls occupied, free where the robot drove.
  const auto& g = *l.last_grid;
  ASSERT_EQ(g.data.size(), static_cast<std::size_t>(g.info.width) * g.info.height);
  int occupied = 0, freec = 0;
  for (auto v : g.data) {
    occupied += v > 65;
    freec += v >= 0 && v < 35;
  }
  EXPECT_GT(occupied, 200);
  EXPECT_GT(freec, 2000);
  int on_path = 0, free_on_path = 0;
  for (const auto& p : l.path) {
    const int cx = static_cast<int>(std::floor((p.x() - g.info.origin.position.x) / g.info.resolution));
    const int cy = static_cast<int>(std::floor((p.y() - g.info.origin.position.y) / g.info.resolution));
    if (cx < 0 || cy < 0 || cx >= static_cast<int>(g.info.width) || cy >= static_cast<int>(g.info.height)) continue;
    ++on_path;
    const int v = g.data[static_cast<std::size_t>(cy) * g.info.width + cx];
    free_on_path += v >= 0 && v < 50;
  }
  ASSERT_GT(on_path, 5);
  EXPECT_GE(free_on_path, on_path * 8 / 10) << "the robot's path is not free in the grid";
  const long inserted = key(l.keys, "inserted");
  std::printf("map_nodelet: %zu occupied voxels (%.1f %% within 0.3 m of a surface; %zu at wall height, "
              "%.1f %%; shifted by 0.8 m: %.1f %%), %zu map points "
              "(%.1f %% within 0.2 m), grid %ux%u: %d occupied %d free, path %d/%d free; "
              "%ld sweeps inserted, insert %s ms mean, %s ms max\n",
              vox.size(), 100.0 * vox_share, walls.size(), 100.0 * wall_share, 100.0 * shifted_share, pts.size(), 100.0 * pts_share, g.info.width, g.info.height,
              occupied, freec, free_on_path, on_path, inserted, l.keys["insert_ms_mean"].c_str(),
              l.keys["insert_ms_max"].c_str());
  EXPECT_GE(inserted, 10);  // 60 sweeps, every 3rd
  EXPECT_EQ(key(l.keys, "drop_no_transform"), -1) << l.keys["drop_no_transform"];
  lock.unlock();

  // ~save_map writes the four files; the .bt reads back.
  dfs_map_test::expectSaveMapWrites(prefix, 0.15, vox.size());
  if (HasFatalFailure()) return;
  dynamic_fusion_slam::SaveMap srv;
  srv.request.path_prefix = "";  // the default prefix
  ASSERT_TRUE(ros::service::call("/mapping/save_map", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  srv.request.path_prefix = "/nonexistent_dir/map";
  ASSERT_TRUE(ros::service::call("/mapping/save_map", srv));
  EXPECT_FALSE(srv.response.success);

  // Bad clouds after the bag (its clock has stopped): each costs the sweep, shows as a key.
  ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>("/points_raw", 10);
  ros::WallDuration(1.0).sleep();
  ros::Time t = ros::Time::now() + ros::Duration(1.0);
  auto cloud = [&](std::size_t n, float value, const std::string& frame, const ros::Time& stamp) {
    sensor_msgs::PointCloud2 c;
    c.header.frame_id = frame;
    c.header.stamp = stamp;
    sensor_msgs::PointCloud2Modifier mod(c);
    mod.setPointCloud2FieldsByString(1, "xyz");
    mod.resize(n);
    sensor_msgs::PointCloud2Iterator<float> x(c, "x"), y(c, "y"), z(c, "z");
    for (std::size_t i = 0; i < n; ++i, ++x, ++y, ++z) *x = *y = *z = value + static_cast<float>(i);
    return c;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pub.publish(cloud(100, nan, "lidar_link", t));                       // all NaN
  ros::WallDuration(0.2).sleep();
  pub.publish(cloud(0, 0.f, "lidar_link", t + ros::Duration(1.0)));   // empty
  ros::WallDuration(0.2).sleep();
  pub.publish(cloud(100, 1.f, "lidar_link", l.first_gt));             // older than the last
  ros::WallDuration(0.2).sleep();
  pub.publish(cloud(100, 1.f, "nowhere_link", t + ros::Duration(2.0)));  // unknown frame
  const ros::WallTime d2 = ros::WallTime::now() + ros::WallDuration(20.0);
  const char* wanted[] = {"drop_all_nan", "drop_empty", "drop_timestamp_backwards", "drop_unknown_frame"};
  while (ros::ok() && ros::WallTime::now() < d2) {
    ros::WallDuration(0.2).sleep();
    std::lock_guard<std::mutex> lk(l.mutex);
    bool all = true;
    for (const char* k : wanted) all &= l.keys.count(k) > 0;
    if (all) break;
  }
  std::lock_guard<std::mutex> lk(l.mutex);
  for (const char* k : wanted) EXPECT_TRUE(l.keys.count(k)) << "diagnostics key missing: " << k;
  EXPECT_GE(key(l.keys, "inserted"), inserted) << "bad clouds must not reset the maps";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "map_nodelet_tester");
  return RUN_ALL_TESTS();
}
