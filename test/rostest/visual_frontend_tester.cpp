// Listens to the visual front-end while the simulated bag plays: stereo measurements arrive at
// close to the camera rate (in bag time), each valid one with a finite, symmetric,
// positive-definite covariance and its quality figures filled; /diagnostics carries the
// front-end's task with the quality keys.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Core>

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
  void diag(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& s : msg->status) {
      if (s.name.find("visual front-end") == std::string::npos) continue;
      for (const auto& kv : s.values) visual[kv.key] = kv.value;
    }
  }
  void debug(const sensor_msgs::Image::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    ++debug_images;
    debug_encoding = m->encoding;
    debug_width = static_cast<int>(m->width);
  }
  std::mutex mutex;
  int debug_images = 0, debug_width = 0;
  std::string debug_encoding;
  std::vector<dynamic_fusion_slam::SensorMeasurement::ConstPtr> msgs;
  std::map<std::string, std::string> visual;
};

TEST(VisualFrontend, MeasurementsAtCameraRateWithCovarianceAndQuality) {
  ros::NodeHandle nh, pnh("~");
  double bag_seconds = 6.0, rate = 20.0, share = 0.8;
  std::string sensor_id = "stereo";
  pnh.getParam("sensor_id", sensor_id);
  const int kind = sensor_id == "rgbd" ? dynamic_fusion_slam::SensorMeasurement::KIND_RGBD
                                       : dynamic_fusion_slam::SensorMeasurement::KIND_STEREO;
  pnh.getParam("bag_seconds", bag_seconds);
  pnh.getParam("camera_rate", rate);
  pnh.getParam("min_rate_share", share);
  Listener l;
  ros::Subscriber ms = nh.subscribe("/measurements", 500, &Listener::meas, &l);
  ros::Subscriber ds = nh.subscribe("/diagnostics", 100, &Listener::diag, &l);
  ros::Subscriber is = nh.subscribe("/visual/debug_image", 5, &Listener::debug, &l);

  // Until the bag is over (bag time), with a wall-clock cap.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(100.0);
  double first = -1.0, last = -1.0;
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
    std::lock_guard<std::mutex> lock(l.mutex);
    if (!l.msgs.empty()) {
      first = l.msgs.front()->header.stamp.toSec();
      last = l.msgs.back()->header.stamp.toSec();
    }
    if (first > 0.0 && last - first > bag_seconds - 0.3 && !l.visual.empty()) break;
  }
  ros::WallDuration(1.0).sleep();
  ros::spinOnce();

  std::lock_guard<std::mutex> lock(l.mutex);
  ASSERT_FALSE(l.msgs.empty()) << "no measurements from the visual front-end";
  int valid = 0;
  double t_prev = -1.0;
  for (const auto& m : l.msgs) {
    EXPECT_EQ(m->sensor_id, sensor_id);
    EXPECT_EQ(m->header.frame_id, "base_link");
    EXPECT_EQ(m->kind, kind);
    EXPECT_GT(m->header.stamp.toSec(), t_prev) << "stamps must increase";
    t_prev = m->header.stamp.toSec();
    if (!m->valid) continue;
    ++valid;
    Eigen::Matrix<double, 6, 6> C;
    for (int i = 0; i < 36; ++i) C(i / 6, i % 6) = m->pose.covariance[i];
    ASSERT_TRUE(C.allFinite()) << "non-finite covariance at " << m->header.stamp;
    EXPECT_LT((C - C.transpose()).cwiseAbs().maxCoeff(), 1e-9 * C.cwiseAbs().maxCoeff() + 1e-15);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(0.5 * (C + C.transpose()));
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "covariance not positive definite";
    const auto& q = m->quality;
    EXPECT_GT(q.feature_count, 20);
    EXPECT_GT(q.tracked_count, 0);
    EXPECT_GT(q.inlier_ratio, 0.0);
    EXPECT_LE(q.inlier_ratio, 1.0);
    EXPECT_GE(q.residual_rms, 0.0);
    EXPECT_GT(q.entropy, 3.0);
    EXPECT_GT(q.illumination_mean, 0.0);
    EXPECT_GT(q.blur, 0.0);
    EXPECT_GT(q.coverage, 0.0);
    EXPECT_FALSE(q.frozen);
    EXPECT_TRUE(std::isfinite(m->pose.pose.position.x) && std::isfinite(m->pose.pose.orientation.w));
  }
  const double span = l.msgs.back()->header.stamp.toSec() - l.msgs.front()->header.stamp.toSec();
  const double measured = span > 0.0 ? (valid - 1) / span : 0.0;
  std::printf("visual_frontend: %zu measurements, %d valid over %.2f s bag time: %.1f Hz valid "
              "(camera %.1f Hz)\n", l.msgs.size(), valid, span, measured, rate);
  EXPECT_GT(span, bag_seconds - 1.0);
  EXPECT_GE(measured, share * rate);
  EXPECT_LE(measured, rate * 1.05);
  ASSERT_FALSE(l.visual.empty()) << "no diagnostics from the visual front-end";
  for (const char* k : {"frames", "valid", "feature_count", "entropy_bits", "illumination_mean",
                        "blur", "coverage", "frozen", "dropout_count"}) {
    EXPECT_TRUE(l.visual.count(k)) << "diagnostics key missing: " << k;
  }
  EXPECT_GT(std::stol(l.visual["valid"]), 0);
  // The debug image is drawn because this test subscribes to it.
  EXPECT_GT(l.debug_images, 10);
  EXPECT_EQ(l.debug_encoding, "bgr8");
  EXPECT_EQ(l.debug_width, 640);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "visual_frontend_tester");
  return RUN_ALL_TESTS();
}
