// The predicted covariance of a relative motion (the innovation covariance of the gate and
// the score): the constant-velocity model against hand-computed values, and the unscented
// transform through the IMU dynamics (Eq. 5) against the linearised propagation.
#include "dynamic_fusion_slam/core/fusion/motion_prediction.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core;

namespace {

GraphOptions graphOptions(const SlidingWindowOptions& o) {
  GraphOptions g;
  g.use_imu = o.use_imu;
  g.imu = o.imu;
  g.motion = o.motion;
  return g;
}

/// One node at t = 0 (at rest, heading 90 degrees) and IMU at rest up to @p until.
void restAt(SlidingWindowGraph& g, const Mat15& cov, double until) {
  NavState s;
  s.pose.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
  g.initialise(s, cov);
  for (double t = 0.0; t <= until + 1e-9; t += 0.005) {
    ImuSample m;
    m.t = t;
    m.accel = Vec3(0.0, 0.0, kGravity);
    g.addImu(m);
  }
}

Mat15 priorCovariance() {
  Vec15 d;
  d << Vec3::Constant(1e-4), Vec3::Constant(1e-4), Vec3::Constant(0.01), Vec3::Constant(1e-6),
      Vec3::Constant(1e-4);
  return d.asDiagonal();
}

}  // namespace

TEST(MotionPrediction, ConstantVelocityModelWithoutImu) {
  SlidingWindowOptions o;
  o.use_imu = false;
  const Mat15 P = priorCovariance();
  SlidingWindowGraph g(graphOptions(o));
  restAt(g, P, 0.0);
  NavState b;
  b.t = 0.2;
  const Mat6 S = predictRelativeMotionCovariance(g, o, 1.0, P, 0.0, 0.2, b);
  // position: accel^2 d^3 / 3 + P_vv d^2 = 4 * 0.008 / 3 + 0.01 * 0.04; rotation: (1 rad/s * d)^2
  const double pos = 4.0 * 0.008 / 3.0 + 0.01 * 0.04;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(S(i, i), pos, 1e-12);
    EXPECT_NEAR(S(3 + i, 3 + i), 0.04, 1e-12);
  }
  EXPECT_NEAR(S(0, 1), 0.0, 1e-15);
  // The pose of node a is held: its 1 cm / 0.6 degree sigma does not enter.
  Mat15 big = P;
  big.topLeftCorner<6, 6>() *= 100.0;
  EXPECT_TRUE(predictRelativeMotionCovariance(g, o, 1.0, big, 0.0, 0.2, b).isApprox(S, 1e-12));
}

TEST(MotionPrediction, UnscentedTransformAgreesWithTheLinearisedPropagation) {
  SlidingWindowOptions o;
  const Mat15 P = priorCovariance();
  SlidingWindowGraph g(graphOptions(o));
  restAt(g, P, 0.6);
  NavState b;
  b.t = 0.5;
  b.pose.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
  const Mat6 ut = predictRelativeMotionCovariance(g, o, 1.0, P, 0.0, 0.5, b);
  o.adaptive.enable_unscented = false;
  const Mat6 lin = predictRelativeMotionCovariance(g, o, 1.0, P, 0.0, 0.5, b);
  ASSERT_TRUE(ut.allFinite());
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(ut(i, i), 0.0);
    EXPECT_NEAR(ut(i, i) / lin(i, i), 1.0, 0.1) << i;  // nearly linear at rest over 0.5 s
  }
  // The velocity uncertainty dominates the position: about P_vv t^2 = 0.01 * 0.25.
  EXPECT_NEAR(ut(0, 0), 0.0025, 0.0008);
  // Longer intervals and a noisier IMU predict more.
  o.adaptive.enable_unscented = true;
  NavState b2 = b;
  b2.t = 0.25;
  EXPECT_LT(predictRelativeMotionCovariance(g, o, 1.0, P, 0.0, 0.25, b2)(0, 0), ut(0, 0));
  EXPECT_GT(predictRelativeMotionCovariance(g, o, 100.0, P, 0.0, 0.5, b)(5, 5), ut(5, 5));
}
