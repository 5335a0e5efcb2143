// Odometry increments composed between arbitrary stamps: whole and cut increments, the
// adjoint transport of the covariance, gaps and bad input.
#include "dynamic_fusion_slam/core/fusion/odometry_buffer.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core;

namespace {

SensorMeasurement increment(double t0, double t1, const Vec3& dp, double yaw, double var) {
  SensorMeasurement m;
  m.sensor_id = "wheel_odom";
  m.kind = SensorKind::Odometry;
  m.t_start = t0;
  m.t_end = t1;
  m.pose.translation() = dp;
  m.pose.linear() = expSO3(Vec3(0, 0, yaw));
  m.covariance = Mat6::Identity() * var;
  return m;
}

}  // namespace

TEST(OdometryBuffer, ComposesWholeAndCutIncrements) {
  OdometryBuffer buf;
  // Straight line at 1 m/s, increments of 0.02 s.
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(buf.add(increment(0.02 * k, 0.02 * (k + 1), Vec3(0.02, 0, 0), 0.0, 1e-6)));
  }
  SensorMeasurement z;
  ASSERT_TRUE(buf.compose(0.0, 0.1, &z));
  EXPECT_NEAR(z.pose.translation().x(), 0.1, 1e-12);
  EXPECT_EQ(z.sensor_id, "wheel_odom");
  EXPECT_EQ(z.kind, SensorKind::Odometry);
  // Pure translation: covariances add (5 x 1e-6).
  EXPECT_NEAR(z.covariance(0, 0), 5e-6, 1e-12);
  // Cut at both ends: [0.01, 0.05] = 0.04 m, covariance 0.5 + 1 + 0.5 increments.
  ASSERT_TRUE(buf.compose(0.01, 0.05, &z));
  EXPECT_NEAR(z.pose.translation().x(), 0.04, 1e-12);
  EXPECT_NEAR(z.covariance(0, 0), 2e-6, 1e-12);
  EXPECT_DOUBLE_EQ(z.t_start, 0.01);
  EXPECT_DOUBLE_EQ(z.t_end, 0.05);
  // Not covered.
  EXPECT_FALSE(buf.compose(0.15, 0.25, &z));
  EXPECT_FALSE(buf.compose(0.1, 0.1, &z));
}

TEST(OdometryBuffer, TurningComposesOnSE3WithAdjointCovariance) {
  OdometryBuffer buf;
  // Two increments: 1 m forward, then a 90 degree turn in place.
  SensorMeasurement a = increment(0.0, 1.0, Vec3(1, 0, 0), 0.0, 0.0);
  a.covariance = Mat6::Zero();
  a.covariance(5, 5) = 1e-4;  // yaw uncertainty of the first increment
  SensorMeasurement b = increment(1.0, 2.0, Vec3::Zero(), M_PI / 2, 0.0);
  b.covariance = Mat6::Identity() * 1e-9;
  ASSERT_TRUE(buf.add(a));
  ASSERT_TRUE(buf.add(b));
  SensorMeasurement z;
  ASSERT_TRUE(buf.compose(0.0, 2.0, &z));
  EXPECT_NEAR(z.pose.translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(logSO3(z.pose.linear()).z(), M_PI / 2, 1e-12);
  // Expressed in the end frame (turned by 90 degrees) the yaw variance stays 1e-4.
  EXPECT_NEAR(z.covariance(5, 5), 1e-4 + 1e-9, 1e-12);
  // Half of the turn: 45 degrees, half of its covariance.
  ASSERT_TRUE(buf.compose(1.0, 1.5, &z));
  EXPECT_NEAR(logSO3(z.pose.linear()).z(), M_PI / 4, 1e-12);
  EXPECT_NEAR(z.covariance(0, 0), 0.5e-9, 1e-15);
  EXPECT_NEAR(adjointSE3(Pose3::Identity()).trace(), 6.0, 1e-15);
}

TEST(OdometryBuffer, GapsAndBadInputAreRefused) {
  OdometryBuffer buf(0.05);
  EXPECT_TRUE(buf.add(increment(0.0, 0.02, Vec3(0.02, 0, 0), 0, 1e-6)));
  EXPECT_TRUE(buf.add(increment(0.5, 0.52, Vec3(0.02, 0, 0), 0, 1e-6)));  // after a gap
  SensorMeasurement z;
  EXPECT_FALSE(buf.compose(0.0, 0.52, &z));  // the hole is longer than max_gap
  EXPECT_TRUE(buf.compose(0.5, 0.52, &z));
  // Overlapping, backwards, non-finite, absolute: refused, buffer unchanged.
  EXPECT_FALSE(buf.add(increment(0.51, 0.6, Vec3(0.02, 0, 0), 0, 1e-6)));
  EXPECT_FALSE(buf.add(increment(0.7, 0.6, Vec3(0.02, 0, 0), 0, 1e-6)));
  EXPECT_FALSE(buf.add(increment(0.6, 0.62, Vec3(std::nan(""), 0, 0), 0, 1e-6)));
  SensorMeasurement abs = increment(0.6, 0.62, Vec3(0.02, 0, 0), 0, 1e-6);
  abs.absolute = true;
  EXPECT_FALSE(buf.add(abs));
  EXPECT_DOUBLE_EQ(buf.coveredUntil(), 0.52);
  buf.trimBefore(0.4);
  EXPECT_DOUBLE_EQ(buf.coveredFrom(), 0.5);
}
