// The real chain in one manager: the simulated bag plays into the LiDAR front-end, the fusion
// nodelet (sliding window) and the map nodelet; the map is placed with the fusion's TF
// map -> odom -> base_link (+ /tf_static), nobody publishes the ground truth as TF. Checks that
// the TF the map nodelet reads is the fusion's (map -> base_link equals /odometry), that the
// occupied voxels and map points lie on the simulated world's surfaces once the map frame is
// aligned to the world (SE(3) alignment of the fused trajectory to /ground_truth: the
// estimator starts at its own origin), that a misplaced copy fails the same check, and that
// ~save_map writes its files.
#include "dynamic_fusion_slam/core/eval/alignment.h"
#include "dynamic_fusion_slam/core/eval/association.h"
#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "dynamic_fusion_slam/ros/conversions.h"
#include "map_surface_check.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace {

namespace core = dynamic_fusion_slam::core;
namespace eval = dynamic_fusion_slam::core::eval;
namespace sim = dynamic_fusion_slam::core::sim;
namespace conv = dynamic_fusion_slam::conversions;

struct Listener {
  void gt(const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    const double t = m->header.stamp.toSec();
    if (gt_traj.empty() || t > gt_traj.back().t) gt_traj.push_back({t, conv::fromMsg(m->pose.pose)});
  }
  void odom(const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    last_odom = m;
    if (first_odom == 0.0) first_odom = m->header.stamp.toSec();
    // 20 Hz is plenty for the alignment (the fusion publishes at every IMU sample and
    // measurement, stamps not always increasing).
    const double t = m->header.stamp.toSec();
    if (est.empty() || t > est.back().t + 0.05) est.push_back({t, conv::fromMsg(m->pose.pose)});
  }
  void voxels(const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    last_voxels = m;
  }
  void points(const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    last_points = m;
  }
  void diag(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& s : msg->status) {
      if (s.name.find("mapping") == std::string::npos || s.name.find("map") == std::string::npos) continue;
      for (const auto& kv : s.values) keys[kv.key] = kv.value;
    }
  }
  std::mutex mutex;
  core::Trajectory gt_traj, est;
  nav_msgs::Odometry::ConstPtr last_odom;
  double first_odom = 0.0;  ///< stamp of the fusion's first pose [s]
  sensor_msgs::PointCloud2::ConstPtr last_voxels, last_points;
  std::map<std::string, std::string> keys;
};

long key(const std::map<std::string, std::string>& k, const std::string& name) {
  auto it = k.find(name);
  return it == k.end() ? -1 : std::atol(it->second.c_str());
}

TEST(MapFusionChain, MapFromTheFusedPosesLiesOnTheWorld) {
  ros::NodeHandle nh, pnh("~");
  double bag_seconds = 6.0, min_voxel_share = 0.97, min_wall_share = 0.95, min_points_share = 0.93;
  std::string scenario, prefix;
  pnh.getParam("bag_seconds", bag_seconds);
  pnh.getParam("min_voxel_share", min_voxel_share);
  pnh.getParam("min_wall_share", min_wall_share);
  pnh.getParam("min_points_share", min_points_share);
  ASSERT_TRUE(pnh.getParam("scenario", scenario));
  ASSERT_TRUE(pnh.getParam("save_prefix", prefix));
  Listener l;
  ros::Subscriber gs = nh.subscribe("/ground_truth", 1000, &Listener::gt, &l);
  ros::Subscriber os = nh.subscribe("/odometry", 2000, &Listener::odom, &l);
  ros::Subscriber vs = nh.subscribe("/map/octomap_cloud", 2, &Listener::voxels, &l);
  ros::Subscriber ps = nh.subscribe("/map/points", 2, &Listener::points, &l);
  ros::Subscriber ds = nh.subscribe("/diagnostics", 100, &Listener::diag, &l);
  tf2_ros::Buffer tf_buffer(ros::Duration(30.0));
  tf2_ros::TransformListener tf_listener(tf_buffer, nh);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // The world the bag was simulated in (same scenario and duration as the bag).
  sim::ScenarioOptions sc = sim::loadScenario(scenario);
  sc.duration = bag_seconds;
  sim::Simulator simulator(sc);
  const sim::World& world = simulator.world();

  // Wait for the bag to finish and the map of its last part to be published.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(60.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::WallDuration(0.2).sleep();
    std::lock_guard<std::mutex> lock(l.mutex);
    const bool played = l.gt_traj.size() > 2 && l.gt_traj.back().t - l.gt_traj.front().t > bag_seconds - 0.3;
    if (played && l.last_voxels && l.last_points && l.last_odom &&
        l.gt_traj.back().t - l.last_voxels->header.stamp.toSec() < 1.5)
      break;
  }
  ros::WallDuration(2.5).sleep();  // the last publication (period 1 s), if any

  std::unique_lock<std::mutex> lock(l.mutex);
  ASSERT_TRUE(l.last_odom) << "no odometry from the fusion";
  ASSERT_TRUE(l.last_voxels) << "no map/octomap_cloud";
  ASSERT_TRUE(l.last_points) << "no map/points";
  EXPECT_EQ(l.last_voxels->header.frame_id, "map");

  // The TF the map nodelet reads is the fusion's: map -> base_link at the last odometry stamp
  // is the fused pose (map and odom coincide until loop closure).
  {
    const nav_msgs::Odometry& o = *l.last_odom;
    std::string why;
    ASSERT_TRUE(tf_buffer.canTransform("map", o.child_frame_id, o.header.stamp, ros::Duration(0.0), &why)) << why;
    const core::Pose3 T_tf = conv::fromMsg(tf_buffer.lookupTransform("map", o.child_frame_id, o.header.stamp).transform);
    const core::Pose3 T_odom = conv::fromMsg(o.pose.pose);
    EXPECT_LT((T_tf.translation() - T_odom.translation()).norm(), 1e-6);
    EXPECT_LT((T_tf.linear() - T_odom.linear()).norm(), 1e-6);
  }

  // The fused trajectory aligned to the ground truth: the map frame in the world.
  ASSERT_GT(l.est.size(), 50u);
  eval::AssociationOptions ao;
  ao.max_dt = 0.02;
  const eval::Association as = eval::associate(l.gt_traj, l.est, ao);
  ASSERT_TRUE(as.ok) << as.error;
  ASSERT_GT(as.gt.size(), 50u);
  const eval::Alignment A = eval::alignTrajectories(as.gt, as.est, eval::AlignmentMode::SE3);
  ASSERT_TRUE(A.ok) << A.error;
  double ate2 = 0.0, final_error = 0.0;
  for (std::size_t k = 0; k < as.gt.size(); ++k) {
    final_error = (A.apply(as.est[k].pose.translation()) - as.gt[k].pose.translation()).norm();
    ate2 += final_error * final_error;
  }
  const double ate = std::sqrt(ate2 / as.gt.size());

  std::vector<Eigen::Vector3d> vox = dfs_map_test::cloudPoints(*l.last_voxels);
  std::vector<Eigen::Vector3d> pts = dfs_map_test::cloudPoints(*l.last_points);
  ASSERT_GT(vox.size(), 2000u) << "implausibly few occupied voxels";
  ASSERT_GT(pts.size(), 2000u);
  for (auto& v : vox) v = A.apply(core::Vec3(v));
  for (auto& p : pts) p = A.apply(core::Vec3(p));
  const double vox_share = dfs_map_test::nearSurfaceShare(world, vox, 0.3);
  const std::vector<Eigen::Vector3d> walls = dfs_map_test::heightBand(vox, 0.5, 2.0);
  ASSERT_GT(walls.size(), 500u);
  const double wall_share = dfs_map_test::nearSurfaceShare(world, walls, 0.3);
  std::vector<Eigen::Vector3d> shifted = walls;
  for (auto& v : shifted) v += Eigen::Vector3d(0.8, 0.8, 0.0);
  const double shifted_share = dfs_map_test::nearSurfaceShare(world, shifted, 0.3);
  const double pts_share = dfs_map_test::nearSurfaceShare(world, pts, 0.2, 7);
  // Sensitivity: the same wall voxels turned by 1 and 3 degrees about the vertical through the
  // trajectory's start (a heading error of the map frame; 3 deg is 0.5 m at 10 m).
  auto turned = [&](double deg) {
    const Eigen::Vector3d c = as.gt.front().pose.translation();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    std::vector<Eigen::Vector3d> out = walls;
    for (auto& v : out) v = c + R * (v - c);
    return dfs_map_test::nearSurfaceShare(world, out, 0.3);
  };
  const double turned1 = turned(1.0), turned3 = turned(3.0);
  const long inserted = key(l.keys, "inserted");
  // Sweeps that start before the fusion's first pose (IMU initialisation) have no TF yet and
  // are dropped as no_transform; later ones must all find the fusion's TF.
  const long no_tf = key(l.keys, "drop_no_transform");
  const int early_sweeps = static_cast<int>(std::ceil((l.first_odom - l.gt_traj.front().t) * 10.0)) + 1;
  std::printf("map_fusion_chain: fused trajectory %zu poses, ATE %.3f m (SE3), last %.3f m; %zu occupied voxels "
              "(%.1f %% within 0.3 m of a surface; %zu at wall height, %.1f %%; shifted by 0.8 m: %.1f %%, "
              "turned by 1 / 3 deg: %.1f / %.1f %%), %zu map points (%.1f %% within 0.2 m); %ld sweeps inserted, "
              "%ld dropped without TF (%d sweeps before the fusion's first pose)\n",
              as.gt.size(), ate, final_error, vox.size(), 100.0 * vox_share, walls.size(), 100.0 * wall_share,
              100.0 * shifted_share, 100.0 * turned1, 100.0 * turned3, pts.size(), 100.0 * pts_share, inserted,
              std::max(0L, no_tf), early_sweeps);
  EXPECT_GT(vox_share, min_voxel_share) << "occupied voxels off the world's surfaces";
  EXPECT_GT(wall_share, min_wall_share) << "wall-height voxels off the world's surfaces";
  EXPECT_LT(shifted_share, 0.6) << "the surface check does not discriminate";
  EXPECT_LT(turned1, min_wall_share) << "the wall check does not see a 1 degree heading error";
  EXPECT_GT(pts_share, min_points_share) << "map points off the world's surfaces";
  EXPECT_GE(inserted, 10);  // 60 sweeps, every 3rd
  EXPECT_LE(no_tf, early_sweeps) << l.keys["drop_no_transform"];
  const std::size_t voxel_count = vox.size();
  lock.unlock();

  dfs_map_test::expectSaveMapWrites(prefix, 0.15, voxel_count);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "map_fusion_chain_tester");
  return RUN_ALL_TESTS();
}
