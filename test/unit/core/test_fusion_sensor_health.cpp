// Eq. 8: health indicator and the healthy/degraded/failed/recovering state machine.
#include "dynamic_fusion_slam/core/fusion/sensor_health.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace dynamic_fusion_slam::core;

namespace {
// A measurement at t whose RMS whitened innovation per component is z (dof 6).
HealthObservation withZ(double t, double z) {
  HealthObservation o;
  o.t = t;
  o.mahalanobis_sq = 6.0 * z * z;
  o.dof = 6;
  return o;
}
HealthOptions small() {
  HealthOptions o;  // l1 1, l2 1, l3 0.5, thresholds 2 / 5, timeout 0.5 s
  o.window = 4;
  o.recovery_frames = 3;
  return o;
}
}  // namespace

TEST(FusionSensorHealth, IndicatorHandComputed) {
  SensorHealth h(small());
  h.update(withZ(0.0, 1.0));
  h.update(withZ(0.1, 2.0));
  h.update(withZ(0.2, 3.0));
  // std_z = sqrt((0 + 1 + 4) / 3), rate = (1 + 1) / 2, no dropouts.
  const HealthReport& r = h.report();
  EXPECT_NEAR(r.std_term, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_NEAR(r.rate_term, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.dropout_term, 0.0);
  EXPECT_NEAR(r.h, std::sqrt(5.0 / 3.0) + 1.0, 1e-12);  // 2.29 > 2
  EXPECT_EQ(r.state, SensorState::Degraded);
}

TEST(FusionSensorHealth, WalksThroughEveryTransition) {
  SensorHealth h(small());
  double t = 0.0;
  auto feed = [&](double z) {
    t += 0.1;
    EXPECT_TRUE(h.update(withZ(t, z)));
    return h.report();
  };
  for (int k = 0; k < 4; ++k) EXPECT_EQ(feed(1.0).state, SensorState::Healthy);
  EXPECT_DOUBLE_EQ(h.report().h, 0.0);
  // {1,1,1,3}: std 1, rate 2/3 -> 1.67 healthy.
  EXPECT_NEAR(feed(3.0).h, 1.0 + 2.0 / 3.0, 1e-12);
  EXPECT_EQ(h.state(), SensorState::Healthy);
  // {1,1,3,3}: std sqrt(2), rate 2/3 -> 2.08: Healthy -> Degraded.
  HealthReport r = feed(3.0);
  EXPECT_NEAR(r.h, std::sqrt(2.0) + 2.0 / 3.0, 1e-12);
  EXPECT_EQ(r.state, SensorState::Degraded);
  EXPECT_TRUE(r.changed);
  EXPECT_EQ(feed(3.0).state, SensorState::Degraded);  // {1,3,3,3}: 2.40
  EXPECT_FALSE(h.report().changed);
  // z = 6: {3,3,3,6} 4.04, {3,3,6,6} 4.81, {3,6,6,6}: sqrt(79/4) + 1 = 5.44 -> Failed.
  EXPECT_EQ(feed(6.0).state, SensorState::Degraded);
  EXPECT_EQ(feed(6.0).state, SensorState::Degraded);
  r = feed(6.0);
  EXPECT_NEAR(r.h, std::sqrt(79.0 / 4.0) + 1.0, 1e-12);
  EXPECT_EQ(r.state, SensorState::Failed);
  // Back to z = 1: {6,6,6,1} 6.0, {6,6,1,1} 5.20 stay Failed; {6,1,1,1} 4.17 -> Recovering.
  EXPECT_EQ(feed(1.0).state, SensorState::Failed);
  EXPECT_EQ(feed(1.0).state, SensorState::Failed);
  r = feed(1.0);
  EXPECT_NEAR(r.h, 2.5 + 5.0 / 3.0, 1e-12);
  EXPECT_EQ(r.state, SensorState::Recovering);
  // Recovering -> Healthy after recovery_frames = 3 good measurements.
  EXPECT_EQ(feed(1.0).state, SensorState::Recovering);
  EXPECT_EQ(h.report().consecutive_good, 1);
  EXPECT_EQ(feed(1.0).state, SensorState::Recovering);
  EXPECT_EQ(feed(1.0).state, SensorState::Healthy);
  // Degraded -> Healthy directly once h drops: {1,1,1,3} 1.67, {1,1,3,3} 2.08 Degraded, then
  // z = 1: {1,3,3,1} 2.75, {3,3,1,1} 2.08, {3,1,1,1} 1.67 -> Healthy.
  feed(3.0);
  EXPECT_EQ(feed(3.0).state, SensorState::Degraded);
  for (int k = 0; k < 4; ++k) feed(1.0);
  EXPECT_EQ(h.state(), SensorState::Healthy);
  // Recovering -> Failed: fail by timeout, then one good measurement, then a burst.
  h.tick(t + 0.6);
  EXPECT_EQ(h.state(), SensorState::Failed);
  t += 0.6;
  EXPECT_EQ(feed(1.0).state, SensorState::Recovering);
  feed(8.0);  // {1, 8}: std sqrt(49/2) = 4.95 + rate 7 -> Failed
  EXPECT_EQ(h.state(), SensorState::Failed);
}

TEST(FusionSensorHealth, TimeoutClearsTheWindowAndRecovers) {
  SensorHealth h(small());
  h.tick(0.0);
  h.update(withZ(0.1, 1.0));
  h.tick(0.5);  // 0.4 s since the last measurement: fine
  EXPECT_EQ(h.state(), SensorState::Healthy);
  h.tick(0.7);  // 0.6 s > 0.5 s
  EXPECT_EQ(h.state(), SensorState::Failed);
  EXPECT_TRUE(h.report().changed);
  // The first measurement after the gap reports the 10 inputs it missed: not counted again.
  HealthObservation o = withZ(2.0, 1.0);
  o.dropout_count = 10;
  h.update(o);
  EXPECT_EQ(h.report().dropouts, 0);
  EXPECT_EQ(h.state(), SensorState::Recovering);
  for (int k = 1; k <= 3; ++k) h.update(withZ(2.0 + 0.1 * k, 1.0));
  EXPECT_EQ(h.state(), SensorState::Healthy);
  // A late measurement after a gap also fails the sensor first (timeout checked on update).
  h.update(withZ(5.0, 1.0));
  EXPECT_EQ(h.state(), SensorState::Recovering);
  EXPECT_DOUBLE_EQ(h.lastStamp(), 5.0);
}

TEST(FusionSensorHealth, RecoveryForgetsTheFailuresDropouts) {
  SensorHealth h;  // defaults: window 20, l3 0.5, failed above 5, recovery_frames 5
  double t = 0.0;
  auto invalid = [&]() {
    HealthObservation o;
    o.t = (t += 0.05);
    o.invalid = true;
    h.update(o);
  };
  for (int k = 0; k < 5; ++k) h.update(withZ(t += 0.05, 1.0));
  for (int k = 0; k < 10; ++k) invalid();
  EXPECT_EQ(h.state(), SensorState::Degraded);  // 10 dropouts: 5.0
  invalid();
  EXPECT_EQ(h.state(), SensorState::Failed);  // 11: 5.5
  invalid();
  // The first valid measurement after the failure: with the 12 invalid ones still in the
  // window h would be 6 and the sensor would stay Failed for 8 more measurements.
  h.update(withZ(t += 0.05, 1.0));
  EXPECT_EQ(h.state(), SensorState::Recovering);
  EXPECT_EQ(h.report().dropouts, 0);
  EXPECT_DOUBLE_EQ(h.report().h, 0.0);
  // Invalid again while Recovering: Failed at once (h alone, 0.5, would not).
  invalid();
  EXPECT_EQ(h.state(), SensorState::Failed);
  // The inputs the first measurement after it reports lost were lost during the failure.
  HealthObservation back = withZ(t += 0.05, 1.0);
  back.dropout_count = 3;
  h.update(back);
  EXPECT_EQ(h.state(), SensorState::Recovering);
  EXPECT_EQ(h.report().dropouts, 0);
  for (int k = 0; k < 4; ++k) h.update(withZ(t += 0.05, 1.0));
  EXPECT_EQ(h.state(), SensorState::Recovering);
  h.update(withZ(t += 0.05, 1.0));
  EXPECT_EQ(h.state(), SensorState::Healthy);
  // Dropouts reported afterwards count as before.
  HealthObservation later = withZ(t += 0.05, 1.0);
  later.dropout_count = 2;
  h.update(later);
  EXPECT_EQ(h.report().dropouts, 2);
}

TEST(FusionSensorHealth, DropoutsGatedAndInvalidCount) {
  SensorHealth h(small());
  h.update(withZ(0.0, 1.0));
  HealthObservation invalid;
  invalid.t = 0.1;
  invalid.invalid = true;
  h.update(invalid);
  HealthObservation gated = withZ(0.2, 20.0);
  gated.gated = true;  // its z does not enter: counts as one dropout
  h.update(gated);
  HealthObservation none;  // no innovation at all
  none.t = 0.3;
  h.update(none);
  EXPECT_EQ(h.report().dropouts, 3);
  EXPECT_NEAR(h.report().h, 1.5, 1e-12);
  EXPECT_EQ(h.state(), SensorState::Healthy);
  HealthObservation lost = withZ(0.4, 1.0);
  lost.dropout_count = 4;  // window {drop, drop, drop, z=1 + 4 dropped}: 7 dropouts
  h.update(lost);
  EXPECT_EQ(h.report().dropouts, 7);
  EXPECT_NEAR(h.report().dropout_term, 3.5, 1e-12);
  EXPECT_NEAR(h.report().h, 3.5, 1e-12);
  EXPECT_EQ(h.state(), SensorState::Degraded);
}

TEST(FusionSensorHealth, NeverSeenSensorFails) {
  SensorHealth h(small());
  h.tick(10.0);
  EXPECT_EQ(h.state(), SensorState::Healthy);
  h.tick(10.4);
  EXPECT_EQ(h.state(), SensorState::Healthy);
  h.tick(10.6);
  EXPECT_EQ(h.state(), SensorState::Failed);
}

TEST(FusionSensorHealth, BadInputIgnored) {
  SensorHealth h(small());
  EXPECT_TRUE(h.update(withZ(1.0, 1.0)));
  EXPECT_FALSE(h.update(withZ(0.5, 1.0)));  // out of order
  EXPECT_FALSE(h.update(withZ(std::numeric_limits<double>::quiet_NaN(), 1.0)));
  HealthObservation nan_d2 = withZ(1.1, 1.0);
  nan_d2.mahalanobis_sq = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(h.update(nan_d2));  // counted as a dropout, no NaN in h
  EXPECT_TRUE(std::isfinite(h.report().h));
  EXPECT_EQ(h.report().dropouts, 1);
  h.tick(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(h.state(), SensorState::Healthy);
  EXPECT_DOUBLE_EQ(h.lastStamp(), 1.1);
}

TEST(FusionSensorHealth, DisabledStaysHealthy) {
  HealthOptions o = HealthOptions::from(AdaptiveFusionOptions().staticFusion());
  EXPECT_FALSE(o.enabled);
  EXPECT_EQ(o.validate(), "");
  SensorHealth h(o);
  for (int k = 0; k < 30; ++k) h.update(withZ(0.1 * k, 10.0));
  h.tick(100.0);
  EXPECT_EQ(h.state(), SensorState::Healthy);
  EXPECT_GT(h.report().h, 5.0);  // still computed
  HealthOptions bad;
  bad.failed_threshold = 1.0;
  EXPECT_NE(bad.validate(), "");
}
