// Message round trips through the conversions (cartographer msg_conversion_test style).
#include "dynamic_fusion_slam/ros/conversions.h"

#include <gtest/gtest.h>

using namespace dynamic_fusion_slam;
using core::Mat6;
using core::Vec3;

TEST(Conversions, TimeRoundTrip) {
  for (double t : {0.0, 1.5, 1403715273.26214, 1000.000000001}) {
    EXPECT_NEAR(conversions::toSec(conversions::toRosTime(t)), t, 1e-9 * std::max(1.0, t) + 1e-9);
  }
  EXPECT_EQ(conversions::toRosTime(-1.0), ros::Time());
}

TEST(Conversions, PoseAndCovarianceRoundTrip) {
  core::Pose3 p = core::Pose3::Identity();
  p.linear() = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  p.translation() = Vec3(1, -2, 3);
  const core::Pose3 back = conversions::fromMsg(conversions::toPoseMsg(p));
  EXPECT_NEAR((back.matrix() - p.matrix()).norm(), 0.0, 1e-12);
  const core::Pose3 back_tf = conversions::fromMsg(conversions::toTransformMsg(p));
  EXPECT_NEAR((back_tf.matrix() - p.matrix()).norm(), 0.0, 1e-12);
  Mat6 c;
  for (int i = 0; i < 36; ++i) c(i / 6, i % 6) = i;
  const auto arr = conversions::covarianceToMsg(c);
  EXPECT_EQ(arr[1], 1.0);  // row-major
  EXPECT_EQ(arr[6], 6.0);
  EXPECT_EQ(conversions::covarianceFromMsg(arr), c);
}

TEST(Conversions, ZeroQuaternionBecomesNonFinite) {
  geometry_msgs::Pose msg;  // all zeros: not a rotation
  EXPECT_FALSE(conversions::fromMsg(msg).matrix().allFinite());
}

TEST(Conversions, MeasurementRoundTrip) {
  core::SensorMeasurement m;
  m.sensor_id = "lidar";
  m.kind = core::SensorKind::Lidar;
  m.t_start = 1000.1;
  m.t_end = 1000.2;
  m.absolute = false;
  m.valid = true;
  m.pose.translation() = Vec3(0.5, 0.01, -0.02);
  m.pose.linear() = Eigen::AngleAxisd(0.05, Vec3::UnitZ()).toRotationMatrix();
  m.covariance = Mat6::Identity() * 1e-3;
  m.covariance(0, 1) = m.covariance(1, 0) = 1e-5;
  m.quality.feature_count = 812;
  m.quality.tracked_count = 700;
  m.quality.inlier_ratio = 0.93;
  m.quality.residual_rms = 0.02;
  m.quality.hessian_eigenvalues = {{1, 2, 3, 4, 5, 6}};
  m.quality.degeneracy = 0.8;
  m.quality.degenerate_direction = Vec3(1, 0, 0);
  m.quality.entropy = 6.5;
  m.quality.illumination_mean = 120;
  m.quality.illumination_change = -3;
  m.quality.blur = 250;
  m.quality.coverage = 0.7;
  m.quality.frozen = true;
  m.quality.dropout_count = 2;
  m.quality.saturated_share = 0.27;
  const auto msg = conversions::toMsg(m, "base_link");
  EXPECT_EQ(msg.header.frame_id, "base_link");
  EXPECT_EQ(msg.kind, dynamic_fusion_slam::SensorMeasurement::KIND_LIDAR);
  const core::SensorMeasurement b = conversions::fromMsg(msg);
  EXPECT_EQ(b.sensor_id, m.sensor_id);
  EXPECT_EQ(b.kind, m.kind);
  EXPECT_NEAR(b.t_start, m.t_start, 1e-6);
  EXPECT_NEAR(b.t_end, m.t_end, 1e-6);
  EXPECT_NEAR((b.pose.matrix() - m.pose.matrix()).norm(), 0.0, 1e-12);
  EXPECT_EQ(b.covariance, m.covariance);
  EXPECT_EQ(b.quality.feature_count, 812);
  EXPECT_EQ(b.quality.tracked_count, 700);
  EXPECT_EQ(b.quality.hessian_eigenvalues, m.quality.hessian_eigenvalues);
  EXPECT_EQ(b.quality.degenerate_direction, m.quality.degenerate_direction);
  EXPECT_DOUBLE_EQ(b.quality.blur, 250);
  EXPECT_TRUE(b.quality.frozen);
  EXPECT_EQ(b.quality.dropout_count, 2);
  EXPECT_DOUBLE_EQ(msg.quality.saturated_share, 0.27);
  EXPECT_DOUBLE_EQ(b.quality.saturated_share, 0.27);
  EXPECT_DOUBLE_EQ(conversions::fromMsg(conversions::toMsg(core::SensorMeasurement(), "b"))
                       .quality.saturated_share,
                   -1.0);  // n/a survives the trip
}

TEST(Conversions, UnknownKindIsInvalid) {
  dynamic_fusion_slam::SensorMeasurement msg;
  msg.kind = 42;
  msg.valid = true;
  EXPECT_FALSE(conversions::fromMsg(msg).valid);
}

TEST(Conversions, RelativeFromOdometry) {
  nav_msgs::Odometry a, b;
  a.header.stamp = ros::Time(10.0);
  b.header.stamp = ros::Time(10.1);
  a.pose.pose.orientation.w = 1.0;
  b.pose.pose.orientation.z = std::sin(0.05);
  b.pose.pose.orientation.w = std::cos(0.05);  // yaw 0.1 rad
  a.pose.pose.position.x = 1.0;
  b.pose.pose.position.x = 1.0;
  b.pose.pose.position.y = 0.2;  // moved along world y while facing x
  const auto m = conversions::relativeFromOdometry(a, b, "wheel_odom");
  EXPECT_EQ(m.sensor_id, "wheel_odom");
  EXPECT_NEAR(m.t_end - m.t_start, 0.1, 1e-9);
  EXPECT_NEAR(m.pose.translation().y(), 0.2, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(m.pose.linear()).angle(), 0.1, 1e-12);
  EXPECT_GT(m.covariance.diagonal().minCoeff(), 0.0);  // zero-covariance odometry still PD
}

TEST(Conversions, StatusMessages) {
  core::FusionStatus st;
  st.t = 12.5;
  st.mode = core::FusionMode::Conservative;
  core::SensorStatus s;
  s.sensor_id = "lidar";
  s.weight = 0.4;
  s.state = core::SensorState::Failed;
  s.last_stamp = 12.0;
  s.dropouts = 3;
  s.mutual_information = 0.02;
  s.mutual_information_floor = 0.3;
  st.sensors.push_back(s);
  const auto w = conversions::toWeightsMsg(st, "base_link");
  ASSERT_EQ(w.sensors.size(), 1u);
  EXPECT_DOUBLE_EQ(w.sensors[0].weight, 0.4);
  EXPECT_DOUBLE_EQ(w.sensors[0].mutual_information, 0.02);
  EXPECT_DOUBLE_EQ(w.sensors[0].mutual_information_floor, 0.3);
  const auto h = conversions::toHealthMsg(st, "base_link");
  EXPECT_EQ(h.mode, dynamic_fusion_slam::SensorHealth::MODE_CONSERVATIVE);
  EXPECT_EQ(h.sensors[0].state, dynamic_fusion_slam::SensorHealthStatus::FAILED);
  EXPECT_DOUBLE_EQ(h.sensors[0].last_stamp_age, 0.5);
  EXPECT_EQ(h.sensors[0].dropouts, 3);
}
