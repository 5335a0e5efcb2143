// The LiDAR front-end nodelet on the simulated bag against the same core run offline in this
// process on the same bag (lidar::LidarOdometry fed by ros/bag_input with the same IMU buffer
// as the nodelet, configured from the nodelet's own parameters and reconfigure values): the relative motions must match sweep
// by sweep and composed over the run within a small tolerance, and both must follow the
// bag's /ground_truth.
#include "dynamic_fusion_slam/core/lidar/body_frame.h"
#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"
#include "dynamic_fusion_slam/ros/bag_input.h"
#include "dynamic_fusion_slam/ros/conversions.h"
#include "dynamic_fusion_slam/ros/lidar_parameters.h"

#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace {

namespace dfs = dynamic_fusion_slam;
using dfs::core::Pose3;

struct Listener {
  void cb(const dfs::SensorMeasurement::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (m->sensor_id == "lidar" && m->valid) msgs.push_back(dfs::conversions::fromMsg(*m));
  }
  std::mutex mutex;
  std::vector<dfs::core::SensorMeasurement> msgs;
};

bool fileExists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

double angleDeg(const Pose3& a, const Pose3& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

/// Ground truth T_map_base from the bag's /ground_truth, nearest in time (it is denser than
/// the sweeps).
struct Truth {
  std::vector<dfs::core::StampedPose> poses;
  Pose3 at(double t) const {
    const dfs::core::StampedPose* best = &poses.front();
    for (const auto& s : poses)
      if (std::abs(s.t - t) < std::abs(best->t - t)) best = &s;
    return best->pose;
  }
};

Truth readTruth(const std::string& bag_path) {
  Truth truth;
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/ground_truth"}));
  for (const auto& mi : view) {
    const auto m = mi.instantiate<nav_msgs::Odometry>();
    if (!m) continue;
    const auto& p = m->pose.pose;
    Pose3 T = Pose3::Identity();
    T.linear() = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z)
                     .normalized()
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    truth.poses.push_back({m->header.stamp.toSec(), T});
  }
  return truth;
}

/// Product of the relative motions in [t0, t1] (each T_body(t_start)_body(t_end)).
Pose3 compose(const std::vector<dfs::core::SensorMeasurement>& ms, double t0, double t1, int* used) {
  Pose3 T = Pose3::Identity();
  *used = 0;
  for (const auto& m : ms) {
    if (m.t_start < t0 - 1e-4 || m.t_end > t1 + 1e-4) continue;
    T = T * m.pose;
    ++*used;
  }
  return T;
}

TEST(LidarOfflineMatch, NodeletMatchesTheOfflineCoreAndTheTruth) {
  ros::NodeHandle nh, pnh("~");
  std::string bag, frontend_ns = "/lidar_frontend";
  double bag_seconds = 6.0, step_tol = 0.005, step_rot_tol = 0.05, run_tol = 0.02, run_rot_tol = 0.2;
  double truth_rel = 0.03, truth_abs = 0.03, truth_rot = 0.5;
  pnh.getParam("bag", bag);
  pnh.getParam("frontend_ns", frontend_ns);
  pnh.getParam("bag_seconds", bag_seconds);
  pnh.getParam("step_tolerance", step_tol);
  pnh.getParam("step_rotation_tolerance_deg", step_rot_tol);
  pnh.getParam("run_tolerance", run_tol);
  pnh.getParam("run_rotation_tolerance_deg", run_rot_tol);
  pnh.getParam("truth_relative_tolerance", truth_rel);
  pnh.getParam("truth_absolute_tolerance", truth_abs);
  pnh.getParam("truth_rotation_tolerance_deg", truth_rot);
  ASSERT_TRUE(fileExists(bag)) << "the simulated bag is made when the tests are built: " << bag;

  // --- online: the nodelet's measurements while the bag plays -----------------------------
  Listener l;
  ros::Subscriber sub = nh.subscribe("/measurements", 500, &Listener::cb, &l);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(150.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
    std::lock_guard<std::mutex> lock(l.mutex);
    if (l.msgs.size() >= 2 && l.msgs.back().t_end - l.msgs.front().t_start > bag_seconds - 0.5) break;
  }
  ros::WallDuration(1.0).sleep();
  ros::spinOnce();
  std::vector<dfs::core::SensorMeasurement> online;
  {
    std::lock_guard<std::mutex> lock(l.mutex);
    online = l.msgs;
  }
  ASSERT_GE(online.size(), 10u) << "too few measurements from the LiDAR front-end nodelet";

  // --- offline: the same core on the same bag, with the nodelet's own options -----------
  const ros::NodeHandle fnh(frontend_ns);
  dfs::LidarNodeletOptions nopt;
  ASSERT_EQ(dfs::loadLidarOptions(fnh, nopt), "");
  dfs::core::lidar::LidarOdometryOptions lo;
  dfs::applyLidarStatic(nopt, lo);
  dfs::LidarConfig config = dfs::LidarConfig::__getDefault__();
  config.__fromServer__(fnh);  // the values the nodelet's reconfigure server started with
  dfs::cleanLidarConfig(config);
  dfs::applyLidarConfig(config, lo);
  ASSERT_EQ(lo.validate(), "");

  // The core directly, fed like the nodelet feeds it: body-frame IMU kept for imu_buffer
  // seconds from the start of the bag (core::Pipeline buffers IMU only once its LiDAR
  // front-end is installed, i.e. from the first sweep on, so its first sweep would differ).
  std::unique_ptr<dfs::core::lidar::LidarOdometry> odo;
  std::deque<dfs::core::ImuSample> imu;
  Pose3 T_base_lidar = Pose3::Identity();
  std::vector<dfs::core::SensorMeasurement> offline;
  dfs::BagInputOptions bo;
  bo.use_odom = false;
  bo.lidar = true;
  dfs::BagInputSinks sinks;
  sinks.imu = [&](const dfs::core::ImuSample& s) {
    if (!nopt.use_imu || !s.gyro.allFinite() || (!imu.empty() && !(s.t > imu.back().t))) return;
    imu.push_back(s);
    while (imu.size() > 2 && imu.front().t < s.t - nopt.imu_buffer) imu.pop_front();
  };
  sinks.lidar_setup = [&](const Pose3& T) {
    T_base_lidar = T;
    lo.R_lidar_imu = T.linear().transpose();  // body-frame gyro -> LiDAR frame, as the nodelet
    odo = std::make_unique<dfs::core::lidar::LidarOdometry>(lo);
    return true;
  };
  sinks.lidar = [&](const dfs::core::lidar::LidarSweep& s) {
    const std::vector<dfs::core::ImuSample> buffered(imu.begin(), imu.end());
    const dfs::core::lidar::LidarResult r = odo->process(s, buffered.empty() ? nullptr : &buffered);
    if (r.valid) offline.push_back(dfs::core::lidar::toBodyFrame(r.measurement, T_base_lidar));
  };
  const dfs::BagInputStats stats = dfs::playBag(bag, bo, sinks);
  ASSERT_GE(offline.size(), 10u) << "the offline core gave too few measurements (" << stats.lidar_sweeps
                                 << " sweeps read)";

  // --- sweep by sweep ------------------------------------------------------------------
  int matched = 0;
  double worst_t = 0.0, worst_r = 0.0;
  for (const auto& m : online) {
    for (const auto& o : offline) {
      if (std::abs(o.t_end - m.t_end) > 1e-4 || std::abs(o.t_start - m.t_start) > 1e-4) continue;
      ++matched;
      worst_t = std::max(worst_t, (o.pose.translation() - m.pose.translation()).norm());
      worst_r = std::max(worst_r, angleDeg(o.pose, m.pose));
      EXPECT_TRUE(m.covariance.allFinite());
      break;
    }
  }
  // --- composed over the nodelet's span, and against the truth ------------------------------
  const double t0 = online.front().t_start, t1 = online.back().t_end;
  int n_on = 0, n_off = 0;
  const Pose3 T_on = compose(online, t0, t1, &n_on);
  const Pose3 T_off = compose(offline, t0, t1, &n_off);
  const Truth truth = readTruth(bag);
  ASSERT_FALSE(truth.poses.empty()) << "no /ground_truth in the bag";
  const Pose3 T_gt = truth.at(t0).inverse() * truth.at(t1);
  const double dist = T_gt.translation().norm();
  const double on_off = (T_on.translation() - T_off.translation()).norm();
  const double off_gt = (T_off.translation() - T_gt.translation()).norm();
  const double on_gt = (T_on.translation() - T_gt.translation()).norm();
  std::printf("lidar_offline_match: nodelet %zu measurements, offline %zu, %d matched by (t_start, t_end); "
              "worst per-sweep difference %.5f m / %.4f deg\n"
              "  over [%.2f, %.2f] s (%d / %d sweeps composed), %.2f m travelled: nodelet-offline %.4f m "
              "%.4f deg, offline-truth %.4f m %.3f deg, nodelet-truth %.4f m %.3f deg\n",
              online.size(), offline.size(), matched, worst_t, worst_r, t0, t1, n_on, n_off, dist, on_off,
              angleDeg(T_on, T_off), off_gt, angleDeg(T_off, T_gt), on_gt, angleDeg(T_on, T_gt));
  EXPECT_GE(matched, static_cast<int>(online.size()) * 9 / 10) << "sweep intervals differ";
  EXPECT_GE(static_cast<int>(online.size()), static_cast<int>(offline.size()) * 9 / 10)
      << "the nodelet dropped sweeps the offline core used";
  EXPECT_LT(worst_t, step_tol);
  EXPECT_LT(worst_r, step_rot_tol);
  EXPECT_LT(on_off, run_tol);
  EXPECT_LT(angleDeg(T_on, T_off), run_rot_tol);
  EXPECT_GT(dist, 1.0);
  EXPECT_LT(off_gt, truth_rel * dist + truth_abs);
  EXPECT_LT(on_gt, truth_rel * dist + truth_abs);
  EXPECT_LT(angleDeg(T_off, T_gt), truth_rot);
  EXPECT_LT(angleDeg(T_on, T_gt), truth_rot);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "lidar_offline_match_tester");
  return RUN_ALL_TESTS();
}
