// Input hygiene: finite values, covariances, stamps.
#include "dynamic_fusion_slam/core/fusion/input_checks.h"

#include <gtest/gtest.h>

#include <limits>

using namespace dynamic_fusion_slam::core;

namespace {
SensorMeasurement goodMeasurement() {
  SensorMeasurement m;
  m.sensor_id = "lidar";
  m.t_start = 1.0;
  m.t_end = 1.1;
  m.pose.translation() = Vec3(0.1, 0, 0);
  m.covariance = Mat6::Identity() * 1e-4;
  return m;
}
}  // namespace

TEST(InputChecks, ImuSample) {
  ImuSample s;
  s.t = 1.0;
  s.accel = Vec3(0, 0, 9.8);
  EXPECT_EQ(checkImuSample(s), InputVerdict::Ok);
  s.gyro.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(checkImuSample(s), InputVerdict::NonFinite);
  s.gyro.x() = 100.0;  // 100 rad/s: absurd for any robot IMU
  EXPECT_EQ(checkImuSample(s), InputVerdict::Absurd);
  s.gyro.x() = 0.0;
  s.accel = Vec3(0, 0, 1e4);
  EXPECT_EQ(checkImuSample(s), InputVerdict::Absurd);
}

TEST(InputChecks, Covariance) {
  EXPECT_TRUE(isValidCovariance(Mat6::Identity()));
  Mat6 c = Mat6::Identity();
  c(0, 0) = 0.0;
  EXPECT_FALSE(isValidCovariance(c));  // singular
  c = Mat6::Identity();
  c(0, 1) = 0.5;
  EXPECT_FALSE(isValidCovariance(c));  // not symmetric
  c(1, 0) = 0.5;
  EXPECT_TRUE(isValidCovariance(c));
  c(0, 1) = c(1, 0) = 2.0;
  EXPECT_FALSE(isValidCovariance(c));  // symmetric but indefinite
  c = Mat6::Identity();
  c(3, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(isValidCovariance(c));
}

TEST(InputChecks, Measurement) {
  EXPECT_EQ(checkMeasurement(goodMeasurement()), InputVerdict::Ok);
  SensorMeasurement m = goodMeasurement();
  m.t_end = m.t_start;  // zero-length relative interval
  EXPECT_EQ(checkMeasurement(m), InputVerdict::BadInterval);
  m.absolute = true;  // an absolute pose at one instant is fine
  EXPECT_EQ(checkMeasurement(m), InputVerdict::Ok);
  m = goodMeasurement();
  m.pose.translation().y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(checkMeasurement(m), InputVerdict::NonFinite);
  m = goodMeasurement();
  m.pose.linear() *= 2.0;  // not a rotation
  EXPECT_EQ(checkMeasurement(m), InputVerdict::NonFinite);
  m = goodMeasurement();
  m.covariance = -Mat6::Identity();
  EXPECT_EQ(checkMeasurement(m), InputVerdict::BadCovariance);
}

TEST(InputChecks, StampGuardDropsOldAndDuplicateKeepsState) {
  StampGuard g;
  EXPECT_EQ(g.accept("imu", 1.0), InputVerdict::Ok);
  EXPECT_EQ(g.accept("imu", 1.0), InputVerdict::Duplicate);
  EXPECT_EQ(g.accept("imu", 0.5), InputVerdict::OutOfOrder);
  EXPECT_DOUBLE_EQ(g.last("imu"), 1.0);  // refusals do not move the last stamp
  EXPECT_EQ(g.accept("lidar", 0.5), InputVerdict::Ok);  // sources are independent
  EXPECT_EQ(g.accept("imu", std::numeric_limits<double>::quiet_NaN()), InputVerdict::NonFinite);
  EXPECT_EQ(g.accept("imu", 1.5), InputVerdict::Ok);
}
