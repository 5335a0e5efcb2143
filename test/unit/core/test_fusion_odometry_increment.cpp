// Odometry readings -> relative measurement: the composed pose and the covariance per axis
// (reported growth, floors on measured axes, the weak floor on unmeasured axes).
#include "dynamic_fusion_slam/core/fusion/odometry_increment.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core;

namespace {

/// A planar odometer's reading: x, y, yaw measured with the given variances, z, roll and
/// pitch reported unknown (1e3), as the simulator and most ROS wheel drivers do.
OdometryReading planar(double t, double x, double y, double yaw, double var_xy, double var_yaw) {
  OdometryReading r;
  r.t = t;
  r.pose.linear() = expSO3(Vec3(0, 0, yaw));
  r.pose.translation() = Vec3(x, y, 0);
  r.covariance.diagonal() << var_xy, var_xy, 1e3, 1e3, 1e3, var_yaw;
  return r;
}

}  // namespace

TEST(OdometryIncrement, PoseIsTheMotionInTheFirstBodyFrame) {
  // Facing +y at (1, 2), then 0.5 m further along +y and turned by 0.1 rad.
  const OdometryReading a = planar(1.0, 1.0, 2.0, M_PI / 2, 0.0, 0.0);
  const OdometryReading b = planar(1.5, 1.0, 2.5, M_PI / 2 + 0.1, 0.0, 0.0);
  const SensorMeasurement m = odometryIncrement(a, b, "wheel_odom");
  EXPECT_EQ(m.sensor_id, "wheel_odom");
  EXPECT_EQ(m.kind, SensorKind::Odometry);
  EXPECT_FALSE(m.absolute);
  EXPECT_DOUBLE_EQ(m.t_start, 1.0);
  EXPECT_DOUBLE_EQ(m.t_end, 1.5);
  EXPECT_NEAR(m.pose.translation().x(), 0.5, 1e-12);  // forward in the body frame at a
  EXPECT_NEAR(m.pose.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(logSO3(m.pose.linear()).z(), 0.1, 1e-12);
}

TEST(OdometryIncrement, MeasuredAxesGetTheReportedGrowthPlusTheFloors) {
  // 0.5 m and 0.1 rad in 0.5 s; the reported variances grow by 4e-4 m^2 and 9e-6 rad^2.
  const OdometryReading a = planar(1.0, 0.0, 0.0, 0.0, 1e-4, 1e-6);
  const OdometryReading b = planar(1.5, 0.5, 0.0, 0.1, 5e-4, 1e-5);
  const Mat6 c = odometryIncrement(a, b, "wheel_odom").covariance;
  const double d2 = 0.25;   // step length^2
  const double a2 = 0.01;   // rotation angle^2
  EXPECT_NEAR(c(0, 0), 4e-4 + 1e-4 * d2 + 1e-6 * 0.5, 1e-10);
  EXPECT_NEAR(c(1, 1), 4e-4 + 1e-4 * d2 + 1e-6 * 0.5, 1e-10);
  EXPECT_NEAR(c(5, 5), 9e-6 + 1e-4 * a2 + 1e-6 * 0.5, 1e-10);
  // Unmeasured axes: 1e-6 per increment (+ (1% of d)^2 on z).
  EXPECT_NEAR(c(2, 2), 1e-6 + 1e-4 * d2, 1e-12);
  EXPECT_NEAR(c(3, 3), 1e-6, 1e-12);
  EXPECT_NEAR(c(4, 4), 1e-6, 1e-12);
  EXPECT_EQ((c - Mat6(c.diagonal().asDiagonal())).norm(), 0.0);
}

TEST(OdometryIncrement, ShrinkingOrConstantReportedCovarianceStillGivesPositiveDefinite) {
  // A driver resetting its covariance (b < a) or reporting a constant one; even a repeated
  // stamp (dt = 0, at rest) must not give a singular covariance.
  for (const double t_b : {1.0, 1.02}) {
    const OdometryReading a = planar(1.0, 0.0, 0.0, 0.0, 1e-2, 1e-2);
    const OdometryReading b = planar(t_b, 0.0, 0.0, 0.0, 1e-3, 1e-2);
    const Mat6 c = odometryIncrement(a, b, "wheel_odom").covariance;
    for (int i = 0; i < 6; ++i) {
      EXPECT_GT(c(i, i), 0.0) << i;
      EXPECT_TRUE(std::isfinite(c(i, i))) << i;
    }
  }
}

TEST(OdometryIncrement, ConstantPartOfTheFloorDoesNotDependOnTheRate) {
  // A robot at rest reporting zero covariance for 1 s, at 50 Hz and at 10 Hz: the summed yaw
  // variance of the increments is the same (it was 5x larger at 50 Hz with a floor per
  // increment).
  const auto summed = [](int hz) {
    double sum = 0.0;
    for (int k = 0; k < hz; ++k) {
      const OdometryReading a = planar(double(k) / hz, 0, 0, 0, 0.0, 0.0);
      const OdometryReading b = planar(double(k + 1) / hz, 0, 0, 0, 0.0, 0.0);
      sum += odometryIncrement(a, b, "wheel_odom").covariance(5, 5);
    }
    return sum;
  };
  EXPECT_NEAR(summed(50), 1e-6, 1e-9);
  EXPECT_NEAR(summed(10), 1e-6, 1e-9);
}
