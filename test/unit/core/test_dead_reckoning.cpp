// Dead-reckoning baselines and the pipeline on synthetic, hand-computed motion.
#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <limits>

using namespace dynamic_fusion_slam::core;

namespace {
ImuSample imu(double t, double yaw_rate) {
  ImuSample s;
  s.t = t;
  s.gyro = Vec3(0, 0, yaw_rate);
  s.accel = Vec3(0, 0, kGravity);
  return s;
}

SensorMeasurement forward(double t0, double t1, double dx, const std::string& id = "wheel_odom") {
  SensorMeasurement m;
  m.sensor_id = id;
  m.t_start = t0;
  m.t_end = t1;
  m.pose.translation() = Vec3(dx, 0, 0);
  m.covariance = Mat6::Identity() * 1e-4;
  return m;
}

std::unique_ptr<Estimator> make(DeadReckoningOptions::Source source) {
  EstimatorOptions o;
  o.dead_reckoning.source = source;
  o.dead_reckoning.init_samples = 20;
  return makeEstimator(o);
}
}  // namespace

TEST(DeadReckoning, FactoryRejectsUnknownNames) {
  EstimatorOptions o;
  o.name = "magic";
  EXPECT_FALSE(o.validate().empty());
  EXPECT_EQ(makeEstimator(o), nullptr);
  o.name = "dead_reckoning";
  EXPECT_NE(makeEstimator(o), nullptr);
}

TEST(DeadReckoning, ImuOdometryDrivesAQuarterCircle) {
  // Yaw rate pi/2 over 1 s while the wheels report 1 m/s: a quarter circle of radius 2/pi.
  auto est = make(DeadReckoningOptions::Source::ImuOdometry);
  Pipeline p(std::move(est));
  for (int i = 0; i < 20; ++i) p.addImu(imu(i * 0.005 - 0.1, 0.0));  // at rest: initialise
  ASSERT_TRUE(p.estimator().hasState());
  const double dt = 0.005;
  int k = 0;
  for (double t = -0.005 + dt; t <= 1.0 + 1e-9; t += dt, ++k) {
    p.addImu(imu(t, t > 0.0 ? M_PI / 2.0 : 0.0));
    if (k % 4 == 3) p.addMeasurement(forward(t - 4 * dt, t, t > 0.0 ? 4 * dt : 0.0));
  }
  const NavState s = p.estimator().state();
  const double r = 2.0 / M_PI;
  EXPECT_NEAR(s.pose.translation().x(), r, 0.03);
  EXPECT_NEAR(s.pose.translation().y(), r, 0.03);
  // Midpoint integration sees the rate step at t = 0 as a ramp over the first interval.
  EXPECT_NEAR(logSO3(s.pose.linear()).z(), M_PI / 2.0 - 0.5 * dt * M_PI / 2.0, 1e-6);
  EXPECT_GT(p.trajectory().size(), 100u);
  EXPECT_TRUE(p.rejections().empty());
  EXPECT_EQ(summarise(p.latencies()).count, p.latencies().size());
}

TEST(DeadReckoning, OdometryComposesRelativeMotions) {
  Pipeline p(make(DeadReckoningOptions::Source::Odometry));
  for (int i = 0; i < 10; ++i) p.addMeasurement(forward(i * 0.1, (i + 1) * 0.1, 0.1));
  EXPECT_NEAR(p.estimator().state().pose.translation().x(), 1.0, 1e-12);
  // Covariance grows with each composed increment.
  EXPECT_NEAR(p.estimator().poseCovariance()(0, 0), 1e-6 + 10 * 1e-4, 1e-9);
}

TEST(DeadReckoning, BadInputIsRefusedAndStateUntouched) {
  Pipeline p(make(DeadReckoningOptions::Source::Odometry));
  p.addMeasurement(forward(0.0, 0.1, 0.1));
  const Vec3 before = p.estimator().state().pose.translation();
  SensorMeasurement nan = forward(0.1, 0.2, std::numeric_limits<double>::quiet_NaN());
  p.addMeasurement(nan);
  p.addMeasurement(forward(0.0, 0.1, 0.1));  // duplicate stamp
  p.addMeasurement(forward(0.0, 0.05, 0.1));  // out of order
  SensorMeasurement bad_cov = forward(0.1, 0.2, 0.1);
  bad_cov.covariance.setZero();
  p.addMeasurement(bad_cov);
  SensorMeasurement invalid = forward(0.1, 0.2, 0.1);
  invalid.valid = false;
  p.addMeasurement(invalid);
  EXPECT_EQ(p.rejections().size(), 5u);
  EXPECT_EQ(p.estimator().state().pose.translation(), before);
  p.addMeasurement(forward(0.1, 0.2, 0.1));
  EXPECT_NEAR(p.estimator().state().pose.translation().x(), 0.2, 1e-12);
  const FusionStatus st = p.estimator().status();
  ASSERT_EQ(st.sensors.size(), 1u);
  EXPECT_EQ(st.sensors[0].rejected, 5);
  EXPECT_EQ(st.sensors[0].accepted, 2);
}

TEST(DeadReckoning, ImuNanAndOutOfOrderNeverReachTheState) {
  Pipeline p(make(DeadReckoningOptions::Source::Imu));
  for (int i = 0; i < 30; ++i) p.addImu(imu(i * 0.005, 0.0));
  ASSERT_TRUE(p.estimator().hasState());
  ImuSample bad = imu(0.2, 0.0);
  bad.accel.x() = std::numeric_limits<double>::quiet_NaN();
  p.addImu(bad);
  p.addImu(imu(0.01, 0.0));
  EXPECT_EQ(p.rejections().size(), 2u);
  EXPECT_TRUE(p.estimator().state().pose.matrix().allFinite());
  EXPECT_NEAR(p.estimator().state().pose.translation().norm(), 0.0, 1e-9);
}
