// Listens to the LiDAR front-end while the simulated bag plays: measurements arrive at the
// sweep rate (in bag time, within a tolerance), each with a finite, symmetric,
// positive-definite covariance, a finite relative pose of plausible size and the quality
// figures filled; /diagnostics carries the front-end's task with the quality keys and the
// lazy registered scan arrives once subscribed.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <map>
#include <mutex>
#include <vector>

namespace {

struct Listener {
  void meas(const dynamic_fusion_slam::SensorMeasurement::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    msgs.push_back(m);
  }
  void scan(const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    ++scans;
    scan_points = m->width * m->height;
  }
  void diag(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& s : msg->status) {
      if (s.name.find("lidar front-end") == std::string::npos) continue;
      for (const auto& kv : s.values) lidar[kv.key] = kv.value;
    }
  }
  std::mutex mutex;
  std::vector<dynamic_fusion_slam::SensorMeasurement::ConstPtr> msgs;
  std::map<std::string, std::string> lidar;
  int scans = 0;
  std::size_t scan_points = 0;
};

TEST(LidarFrontend, MeasurementsAtSweepRateWithPositiveDefiniteCovariance) {
  ros::NodeHandle nh, pnh("~");
  double bag_seconds = 6.0, rate = 10.0, tol = 0.1;
  pnh.getParam("bag_seconds", bag_seconds);
  pnh.getParam("sweep_rate", rate);
  pnh.getParam("rate_tolerance", tol);
  Listener l;
  ros::Subscriber ms = nh.subscribe("/measurements", 500, &Listener::meas, &l);
  ros::Subscriber ss = nh.subscribe("/lidar/registered_scan", 5, &Listener::scan, &l);
  ros::Subscriber ds = nh.subscribe("/diagnostics", 100, &Listener::diag, &l);

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(100.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
    std::lock_guard<std::mutex> lock(l.mutex);
    if (l.msgs.size() >= 2 && l.msgs.back()->header.stamp.toSec() -
                                      l.msgs.front()->header.stamp.toSec() > bag_seconds - 0.5 &&
        !l.lidar.empty())
      break;
  }
  ros::WallDuration(1.0).sleep();
  ros::spinOnce();

  std::lock_guard<std::mutex> lock(l.mutex);
  ASSERT_GE(l.msgs.size(), 2u) << "no measurements from the LiDAR front-end";
  int valid = 0;
  double t_prev = -1.0, max_step = 0.0;
  for (const auto& m : l.msgs) {
    EXPECT_EQ(m->sensor_id, "lidar");
    EXPECT_EQ(m->header.frame_id, "base_link");
    EXPECT_EQ(m->kind, dynamic_fusion_slam::SensorMeasurement::KIND_LIDAR);
    EXPECT_FALSE(m->absolute);
    EXPECT_GT(m->header.stamp.toSec(), t_prev) << "stamps must increase";
    t_prev = m->header.stamp.toSec();
    ASSERT_TRUE(m->valid) << "the nodelet publishes valid measurements only";
    ++valid;
    Eigen::Matrix<double, 6, 6> C;
    for (int i = 0; i < 36; ++i) C(i / 6, i % 6) = m->pose.covariance[i];
    ASSERT_TRUE(C.allFinite()) << "non-finite covariance at " << m->header.stamp;
    EXPECT_LT((C - C.transpose()).cwiseAbs().maxCoeff(), 1e-9 * C.cwiseAbs().maxCoeff() + 1e-15);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(0.5 * (C + C.transpose()));
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "covariance not positive definite";
    const auto& p = m->pose.pose;
    ASSERT_TRUE(std::isfinite(p.position.x) && std::isfinite(p.position.y) &&
                std::isfinite(p.position.z) && std::isfinite(p.orientation.w));
    // 0.1 s of a ground robot: well under a metre.
    max_step = std::max(max_step, std::sqrt(p.position.x * p.position.x +
                                            p.position.y * p.position.y + p.position.z * p.position.z));
    const auto& q = m->quality;
    EXPECT_GT(q.feature_count, 30);
    EXPECT_GT(q.inlier_ratio, 0.3);
    EXPECT_LE(q.inlier_ratio, 1.0);
    EXPECT_GE(q.residual_rms, 0.0);
    EXPECT_GE(q.degeneracy, 0.0);
    EXPECT_LE(q.degeneracy, 1.0);
    EXPECT_GT(q.hessian_eigenvalues[5], 0.0) << "Hessian eigenvalues missing";
  }
  EXPECT_LT(max_step, 0.5);
  const double span = l.msgs.back()->header.stamp.toSec() - l.msgs.front()->header.stamp.toSec();
  const double measured = (valid - 1) / span;
  std::printf("lidar_frontend: %d valid measurements over %.2f s bag time: %.2f Hz (sweeps %.1f Hz); "
              "largest step %.3f m; %d registered scans seen\n",
              valid, span, measured, rate, max_step, l.scans);
  EXPECT_GT(span, bag_seconds - 1.5);
  EXPECT_NEAR(measured, rate, tol * rate);
  ASSERT_FALSE(l.lidar.empty()) << "no diagnostics from the LiDAR front-end";
  for (const char* k : {"sweeps", "valid", "feature_count", "inlier_ratio", "degeneracy",
                        "hessian_eigenvalues", "degenerate_direction", "residual_rms_m",
                        "dropout_count", "sweep_ms"}) {
    EXPECT_TRUE(l.lidar.count(k)) << "diagnostics key missing: " << k;
  }
  EXPECT_GT(std::stol(l.lidar["valid"]), 0);
  EXPECT_GT(l.scans, 0) << "the registered scan is published once someone subscribes";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "lidar_frontend_tester");
  return RUN_ALL_TESTS();
}
