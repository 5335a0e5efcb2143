// Strapdown propagation and at-rest initialisation against hand-computed motion.
#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace dynamic_fusion_slam::core;

namespace {
ImuSample sample(double t, const Vec3& gyro, const Vec3& accel) {
  ImuSample s;
  s.t = t;
  s.gyro = gyro;
  s.accel = accel;
  return s;
}
}  // namespace

TEST(Strapdown, ExpLogRoundTrip) {
  for (const Vec3& w : {Vec3(0.1, -0.2, 0.3), Vec3(1e-10, 0, 0), Vec3(0, 0, 3.0)}) {
    EXPECT_NEAR((logSO3(expSO3(w)) - w).norm(), 0.0, 1e-9);
  }
  const Mat3 R = expSO3(Vec3(0.3, 0.2, -0.1));
  EXPECT_NEAR((R.transpose() * R - Mat3::Identity()).norm(), 0.0, 1e-12);
}

TEST(Strapdown, AtRestStaysPut) {
  NavState s;
  const Vec3 f(0, 0, kGravity);
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(strapdownStep(s, sample(i * 0.005, Vec3::Zero(), f),
                              sample((i + 1) * 0.005, Vec3::Zero(), f)));
  }
  EXPECT_NEAR(s.pose.translation().norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.velocity.norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.t, 1.0, 1e-12);
}

TEST(Strapdown, ConstantAccelerationGivesHalfATSquared) {
  NavState s;
  const Vec3 f(1.0, 0, kGravity);  // 1 m/s^2 forward, level
  for (int i = 0; i < 400; ++i) {
    strapdownStep(s, sample(i * 0.005, Vec3::Zero(), f), sample((i + 1) * 0.005, Vec3::Zero(), f));
  }
  EXPECT_NEAR(s.pose.translation().x(), 0.5 * 1.0 * 2.0 * 2.0, 1e-9);
  EXPECT_NEAR(s.velocity.x(), 2.0, 1e-9);
}

TEST(Strapdown, ConstantYawRateIntegratesAngle) {
  NavState s;
  const Vec3 w(0, 0, 0.5);
  const Vec3 f(0, 0, kGravity);
  for (int i = 0; i < 200; ++i) strapdownStep(s, sample(i * 0.01, w, f), sample((i + 1) * 0.01, w, f));
  const Vec3 rv = logSO3(s.pose.linear());
  EXPECT_NEAR(rv.z(), 1.0, 1e-9);
  EXPECT_NEAR(s.pose.translation().norm(), 0.0, 1e-9);  // spinning in place, gravity cancels
}

TEST(Strapdown, RefusesBadStepsWithoutTouchingState) {
  NavState s;
  s.pose.translation() = Vec3(1, 2, 3);
  const Vec3 f(0, 0, kGravity);
  EXPECT_FALSE(strapdownStep(s, sample(1.0, Vec3::Zero(), f), sample(1.0, Vec3::Zero(), f)));
  EXPECT_FALSE(strapdownStep(s, sample(1.0, Vec3::Zero(), f), sample(0.5, Vec3::Zero(), f)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(strapdownStep(s, sample(1.0, Vec3(nan, 0, 0), f), sample(1.1, Vec3::Zero(), f)));
  EXPECT_EQ(s.pose.translation(), Vec3(1, 2, 3));
  EXPECT_TRUE(s.pose.matrix().allFinite());
}

TEST(Strapdown, InitialiseAtRestFindsTiltAndBias) {
  // Body pitched by 10 degrees, gyro bias (0.01, -0.02, 0.045): a Jackal-like offset.
  const Mat3 R_wb = expSO3(Vec3(0, 10.0 * M_PI / 180.0, 0));
  const Vec3 f_body = R_wb.transpose() * Vec3(0, 0, kGravity);
  const Vec3 bias(0.01, -0.02, 0.045);
  std::vector<ImuSample> samples;
  for (int i = 0; i < 100; ++i) {
    const double jitter = 1e-3 * std::sin(i);
    samples.push_back(sample(i * 0.01, bias + Vec3::Constant(jitter), f_body + Vec3::Constant(jitter)));
  }
  NavState s;
  std::string why;
  ASSERT_TRUE(initialiseAtRest(samples, s, 0.05, &why)) << why;
  EXPECT_NEAR((s.gyro_bias - bias).norm(), 0.0, 1e-4);
  // The estimated attitude maps the measured force onto world up (the jitter moves the mean
  // force direction by ~1e-6 rad).
  EXPECT_NEAR((s.pose.linear() * f_body.normalized() - Vec3::UnitZ()).norm(), 0.0, 1e-5);
}

TEST(Strapdown, InitialiseRefusesMotionAndTooFewSamples) {
  std::vector<ImuSample> moving;
  for (int i = 0; i < 100; ++i) {
    moving.push_back(sample(i * 0.01, Vec3(0, 0, (i % 2) ? 1.0 : -1.0), Vec3(0, 0, kGravity)));
  }
  NavState s;
  std::string why;
  EXPECT_FALSE(initialiseAtRest(moving, s, 0.05, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_FALSE(initialiseAtRest({sample(0, Vec3::Zero(), Vec3(0, 0, kGravity))}, s));
  std::vector<ImuSample> falling(50, sample(0, Vec3::Zero(), Vec3::Zero()));
  EXPECT_FALSE(initialiseAtRest(falling, s));
}
