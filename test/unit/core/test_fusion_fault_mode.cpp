// Fault tolerance: observability table, mode decision, conservative step, re-anchoring.
#include "dynamic_fusion_slam/core/fusion/fault_mode.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace dynamic_fusion_slam::core;

namespace {
SensorObservability sensor(const std::string& id, SensorKind kind,
                           SensorState state = SensorState::Healthy) {
  SensorObservability s;
  s.sensor_id = id;
  s.kind = kind;
  s.state = state;
  return s;
}
SensorObservability degenerateLidar(const Vec3& dir) {
  SensorObservability s = sensor("lidar", SensorKind::Lidar);
  s.degeneracy = 0.8;
  s.degenerate_direction = dir;
  return s;
}
}  // namespace

TEST(FusionFaultMode, ObservabilityTable) {
  const FaultModeOptions o;
  EXPECT_TRUE(observedTranslation(sensor("imu", SensorKind::Imu), o).isZero());
  for (SensorKind k : {SensorKind::Lidar, SensorKind::Stereo, SensorKind::Rgbd, SensorKind::Odometry}) {
    EXPECT_TRUE(observedTranslation(sensor("s", k), o).isIdentity());
    EXPECT_TRUE(observedTranslation(sensor("s", k, SensorState::Failed), o).isZero());
    EXPECT_TRUE(observedTranslation(sensor("s", k, SensorState::Recovering), o).isIdentity());
  }
  SensorObservability off = sensor("s", SensorKind::Lidar);
  off.enabled = false;
  EXPECT_TRUE(observedTranslation(off, o).isZero());
  // Degenerate along x (given unnormalised): observes the y-z plane.
  const Mat3 p = observedTranslation(degenerateLidar(Vec3(2, 0, 0)), o);
  EXPECT_TRUE(p.isApprox(Vec3(0, 1, 1).asDiagonal().toDenseMatrix()));
  EXPECT_TRUE(observedTranslation(degenerateLidar(Vec3::Zero()), o).isZero());  // no direction
  SensorObservability mild = degenerateLidar(Vec3::UnitX());
  mild.degeneracy = 0.4;  // below the threshold: full
  EXPECT_TRUE(observedTranslation(mild, o).isIdentity());
}

TEST(FusionFaultMode, ModeDecision) {
  const FaultModeOptions o;
  ModeDecision d = decideFusionMode({sensor("imu", SensorKind::Imu), sensor("lidar", SensorKind::Lidar),
                                     sensor("stereo", SensorKind::Stereo)}, o);
  EXPECT_EQ(d.mode, FusionMode::Normal);
  EXPECT_EQ(d.observed_rank, 3);
  EXPECT_TRUE(d.unobserved.isZero(1e-12));

  // Dark corridor: stereo failed, LiDAR degenerate along the corridor (x): x unobserved.
  d = decideFusionMode({sensor("imu", SensorKind::Imu), degenerateLidar(Vec3::UnitX()),
                        sensor("stereo", SensorKind::Stereo, SensorState::Failed)}, o);
  EXPECT_EQ(d.mode, FusionMode::Conservative);
  EXPECT_EQ(d.observed_rank, 2);
  EXPECT_TRUE(d.unobserved.isApprox(Vec3(1, 0, 0).asDiagonal().toDenseMatrix(), 1e-12));
  EXPECT_NE(d.reason.find("stereo"), std::string::npos);

  // Same corridor with the camera working: fully observed, but degraded.
  d = decideFusionMode({sensor("imu", SensorKind::Imu), degenerateLidar(Vec3::UnitX()),
                        sensor("stereo", SensorKind::Stereo)}, o);
  EXPECT_EQ(d.mode, FusionMode::Degraded);
  EXPECT_EQ(d.observed_rank, 3);

  // Two LiDARs degenerate along different directions complement each other.
  SensorObservability l2 = degenerateLidar(Vec3::UnitY());
  l2.sensor_id = "lidar2";
  d = decideFusionMode({degenerateLidar(Vec3::UnitX()), l2}, o);
  EXPECT_EQ(d.observed_rank, 3);
  EXPECT_EQ(d.mode, FusionMode::Degraded);

  // IMU alone, everything failed, nothing at all: conservative, nothing observed.
  for (const auto& set : {std::vector<SensorObservability>{sensor("imu", SensorKind::Imu)},
                          std::vector<SensorObservability>{
                              sensor("imu", SensorKind::Imu),
                              sensor("lidar", SensorKind::Lidar, SensorState::Failed),
                              sensor("odom", SensorKind::Odometry, SensorState::Failed)},
                          std::vector<SensorObservability>{}}) {
    d = decideFusionMode(set, o);
    EXPECT_EQ(d.mode, FusionMode::Conservative);
    EXPECT_EQ(d.observed_rank, 0);
    EXPECT_TRUE(d.unobserved.isApprox(Mat3::Identity(), 1e-12));
  }
  // Wheel odometry alone observes the relative motion; a recovering LiDAR is usable but
  // degraded.
  EXPECT_EQ(decideFusionMode({sensor("imu", SensorKind::Imu), sensor("odom", SensorKind::Odometry)}, o).mode,
            FusionMode::Normal);
  EXPECT_EQ(decideFusionMode({sensor("imu", SensorKind::Imu),
                              sensor("lidar", SensorKind::Lidar, SensorState::Recovering)}, o).mode,
            FusionMode::Degraded);

  // Fault tolerance off: never conservative.
  FaultModeOptions off = FaultModeOptions::from(AdaptiveFusionOptions().staticFusion());
  EXPECT_FALSE(off.enabled);
  d = decideFusionMode({sensor("imu", SensorKind::Imu), sensor("lidar", SensorKind::Lidar, SensorState::Failed)}, off);
  EXPECT_EQ(d.mode, FusionMode::Degraded);
  EXPECT_EQ(d.observed_rank, 0);
}

TEST(FusionFaultMode, CovarianceScalePerState) {
  const FaultModeOptions o;
  EXPECT_DOUBLE_EQ(sensorCovarianceScale(SensorState::Healthy, o), 1.0);
  EXPECT_DOUBLE_EQ(sensorCovarianceScale(SensorState::Degraded, o), 4.0);
  EXPECT_DOUBLE_EQ(sensorCovarianceScale(SensorState::Recovering, o), 4.0);
  EXPECT_TRUE(std::isinf(sensorCovarianceScale(SensorState::Failed, o)));
  FaultModeOptions off = o;
  off.enabled = false;
  EXPECT_DOUBLE_EQ(sensorCovarianceScale(SensorState::Failed, off), 1.0);
}

TEST(FusionFaultMode, VelocityDecayOnTheUnobservedDirections) {
  const Mat3 px = Vec3(1, 0, 0).asDiagonal();
  const Vec3 v = decayVelocity(Vec3(1, 2, 0), px, 0.2, 0.5);
  EXPECT_NEAR(v.x(), std::exp(-0.1), 1e-15);  // 0.904837
  EXPECT_DOUBLE_EQ(v.y(), 2.0);
  // Ten steps of 0.1 s = one step of 1 s (exponential decay composes).
  Vec3 w(1, 0, 0);
  for (int k = 0; k < 10; ++k) w = decayVelocity(w, px, 0.2, 0.1);
  EXPECT_NEAR(w.x(), std::exp(-0.2), 1e-14);
  // Bad input: unchanged.
  EXPECT_EQ(decayVelocity(Vec3(1, 2, 3), px, 0.2, -1.0), Vec3(1, 2, 3));
  EXPECT_EQ(decayVelocity(Vec3(1, 2, 3), px, std::numeric_limits<double>::quiet_NaN(), 0.1), Vec3(1, 2, 3));
}

TEST(FusionFaultMode, ConservativeCovarianceGrowsHonestly) {
  const Mat3 px = Vec3(1, 0, 0).asDiagonal();
  // From zero covariance, sigma_a = 0.1 m/s^2/sqrt(Hz), dt = 1 s, v = (1, 0, 0), decay 0.2.
  ConservativeStep s = conservativePropagate(Vec3(1, 0, 0), Mat6::Zero(), px, 0.2, 0.1, 1.0);
  const double dv = std::exp(-0.2) - 1.0;  // -0.181269
  EXPECT_NEAR(s.velocity_correction.x(), dv, 1e-15);
  EXPECT_NEAR(s.velocity.x(), std::exp(-0.2), 1e-15);
  EXPECT_NEAR(s.covariance(0, 0), 0.01 / 3.0, 1e-15);
  EXPECT_NEAR(s.covariance(0, 3), 0.005, 1e-15);
  EXPECT_NEAR(s.covariance(3, 3), 0.01 + dv * dv, 1e-15);  // the prior's correction counted
  EXPECT_NEAR(s.covariance(4, 4), 0.01, 1e-15);
  // Over many steps from an initial covariance: velocity decays, covariance never shrinks.
  Mat6 cov = Mat6::Identity() * 1e-4;
  Vec3 v(2, 1, 0);
  for (int k = 0; k < 100; ++k) {
    const ConservativeStep st = conservativePropagate(v, cov, px, 0.2, 0.05, 0.05);
    const Mat3 grow = st.covariance.block<3, 3>(3, 3) - cov.block<3, 3>(3, 3);
    const Eigen::SelfAdjointEigenSolver<Mat3> es(grow);
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-15);  // the velocity covariance only grows
    EXPECT_GE(st.covariance.trace(), cov.trace());
    cov = st.covariance;
    v = st.velocity;
  }
  EXPECT_NEAR(v.x(), 2.0 * std::exp(-0.2 * 5.0), 1e-12);
  EXPECT_DOUBLE_EQ(v.y(), 1.0);
  EXPECT_TRUE(cov.allFinite());
  // Bad input: unchanged.
  const ConservativeStep bad = conservativePropagate(Vec3(1, 0, 0), Mat6::Identity(), px, 0.2, 0.1, 0.0);
  EXPECT_TRUE(bad.covariance.isIdentity());
}

TEST(FusionFaultMode, ReanchoringLimitedToSigmas) {
  const Eigen::Matrix2d cov = Eigen::Vector2d(4.0, 1.0).asDiagonal();  // sigma 2 and 1
  LimitedCorrection c = limitReanchoring(Eigen::Vector2d(6.0, 0.0), cov, 3.0);  // 3 sigma
  EXPECT_TRUE(c.valid);
  EXPECT_FALSE(c.limited);
  EXPECT_NEAR(c.mahalanobis, 3.0, 1e-12);
  EXPECT_TRUE(c.applied.isApprox(Eigen::Vector2d(6.0, 0.0)));
  EXPECT_TRUE(c.remaining.isZero());
  c = limitReanchoring(Eigen::Vector2d(12.0, 0.0), cov, 3.0);  // 6 sigma: half applied
  EXPECT_TRUE(c.limited);
  EXPECT_NEAR(c.scale, 0.5, 1e-12);
  EXPECT_TRUE(c.applied.isApprox(Eigen::Vector2d(6.0, 0.0)));
  EXPECT_TRUE(c.remaining.isApprox(Eigen::Vector2d(6.0, 0.0)));
  // Correlated covariance: the applied step sits exactly on the reanchor_sigma ellipsoid.
  Eigen::Matrix3d full;
  full << 2, 0.5, 0, 0.5, 1, 0.2, 0, 0.2, 0.5;
  const Eigen::Vector3d delta(3, -4, 5);
  c = limitReanchoring(delta, full, 2.0);
  ASSERT_TRUE(c.limited);
  EXPECT_NEAR(std::sqrt(c.applied.dot(full.ldlt().solve(c.applied))), 2.0, 1e-12);
  EXPECT_TRUE((c.applied + c.remaining).isApprox(delta));
  // Bad input: nothing applied.
  c = limitReanchoring(Eigen::Vector2d(1, 0), -cov, 3.0);
  EXPECT_FALSE(c.valid);
  EXPECT_TRUE(c.applied.isZero());
  EXPECT_TRUE(c.remaining.isApprox(Eigen::Vector2d(1, 0)));
  c = limitReanchoring(Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0), cov, 3.0);
  EXPECT_FALSE(c.valid);
  EXPECT_TRUE(c.remaining.isZero());
  EXPECT_FALSE(limitReanchoring(Eigen::Vector3d(1, 0, 0), cov, 3.0).valid);  // size mismatch
}

TEST(FusionFaultMode, ModeTrackerFlagsTheReanchoringStep) {
  ModeDecision normal, conservative, degraded;
  conservative.mode = FusionMode::Conservative;
  degraded.mode = FusionMode::Degraded;
  ModeTracker now;  // exit_frames 1
  EXPECT_EQ(now.update(normal), FusionMode::Normal);
  EXPECT_EQ(now.update(conservative), FusionMode::Conservative);
  EXPECT_FALSE(now.reanchor());
  EXPECT_EQ(now.update(degraded), FusionMode::Degraded);
  EXPECT_TRUE(now.reanchor());  // the step that leaves Conservative
  EXPECT_EQ(now.update(normal), FusionMode::Normal);
  EXPECT_FALSE(now.reanchor());

  FaultModeOptions o;
  o.conservative_exit_frames = 3;
  ModeTracker slow(o);
  slow.update(conservative);
  EXPECT_EQ(slow.update(normal), FusionMode::Conservative);
  EXPECT_EQ(slow.update(conservative), FusionMode::Conservative);  // flapping restarts the count
  EXPECT_EQ(slow.update(normal), FusionMode::Conservative);
  EXPECT_EQ(slow.update(normal), FusionMode::Conservative);
  EXPECT_FALSE(slow.reanchor());
  EXPECT_EQ(slow.update(normal), FusionMode::Normal);
  EXPECT_TRUE(slow.reanchor());
}

TEST(FusionFaultMode, OptionsFromFusionCfg) {
  AdaptiveFusionOptions a;
  a.reanchor_sigma = 2.0;
  EXPECT_DOUBLE_EQ(FaultModeOptions::from(a).degeneracy_threshold, FaultModeOptions().degeneracy_threshold);
  EXPECT_EQ(FaultModeOptions::from(a).conservative_exit_frames, FaultModeOptions().conservative_exit_frames);
  a.degeneracy_threshold = 0.8;
  a.conservative_exit_frames = 4;
  const FaultModeOptions f = FaultModeOptions::from(a);
  EXPECT_DOUBLE_EQ(f.reanchor_sigma, 2.0);
  EXPECT_DOUBLE_EQ(f.degeneracy_threshold, 0.8);
  EXPECT_EQ(f.conservative_exit_frames, 4);
  EXPECT_DOUBLE_EQ(f.velocity_decay, 0.2);
  EXPECT_EQ(f.validate(), "");
  FaultModeOptions bad = f;
  bad.degraded_inflation = 0.5;
  EXPECT_NE(bad.validate(), "");
}
