// The chaining of map-based front-ends' increments: composition, covariance with drift, and
// when a chain continues, survives a refused step, or restarts.
#include "dynamic_fusion_slam/core/fusion/measurement_chain.h"
#include "dynamic_fusion_slam/core/fusion/innovation_gate.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core;

namespace {

SensorMeasurement step(double t0, double t1, double dx, double yaw = 0.0,
                       SensorKind kind = SensorKind::Lidar) {
  SensorMeasurement m;
  m.sensor_id = kind == SensorKind::Lidar ? "lidar" : "stereo";
  m.kind = kind;
  m.t_start = t0;
  m.t_end = t1;
  m.pose = Eigen::Translation3d(dx, 0.0, 0.0) * Eigen::AngleAxisd(yaw, Vec3::UnitZ());
  m.covariance = Mat6::Identity() * 1e-4;
  return m;
}

const auto kKnown = [](double) { return true; };

/// Default options with the LiDAR drift model set: fixed rates [m/m, rad/m] and the parts per
/// step sigma [1/m].
ChainOptions withLidarDrift(double fixed_t, double fixed_r, double per_sigma_t, double per_sigma_r) {
  ChainOptions o;
  o.lidar_drift_translation = fixed_t;
  o.lidar_drift_rotation = fixed_r;
  o.lidar_drift_per_sigma = per_sigma_t;
  o.lidar_drift_rotation_per_sigma = per_sigma_r;
  return o;
}

}  // namespace

TEST(MeasurementChain, ComposesStepsFromTheAnchorWithDriftingCovariance) {
  ChainOptions o;
  MeasurementChains c(o);
  SensorMeasurement z = c.extend(step(0.0, 0.1, 0.1, 0.1), kKnown);
  c.close("lidar", 0.1, false);
  EXPECT_EQ(z.t_start, 0.0);
  EXPECT_EQ(z.covariance, Mat6::Identity() * 1e-4) << "a first link is the step itself";
  z = c.extend(step(0.1, 0.2, 0.1, 0.1), kKnown);
  c.close("lidar", 0.2, false);
  z = c.extend(step(0.2, 0.3, 0.1, 0.1), kKnown);
  EXPECT_EQ(z.t_start, 0.0);
  EXPECT_EQ(z.t_end, 0.3);
  EXPECT_EQ(c.links("lidar"), 3);
  // Three steps of 0.1 m, turning 0.1 rad after each: by hand.
  const Vec3 p(0.1 + 0.1 * std::cos(0.1) + 0.1 * std::cos(0.2), 0.1 * std::sin(0.1) + 0.1 * std::sin(0.2), 0.0);
  EXPECT_NEAR((z.pose.translation() - p).norm(), 0.0, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(z.pose.linear()).angle(), 0.3, 1e-12);
  // 2x the step plus the drift over 0.3 m of path (the steps' sigma is 0.01 m and rad).
  const double st = (o.lidar_drift_translation + o.lidar_drift_per_sigma * 0.01) * 0.3;
  const double sr = (o.lidar_drift_rotation + o.lidar_drift_rotation_per_sigma * 0.01) * 0.3;
  EXPECT_GT(st, 0.0);
  EXPECT_GT(sr, 0.0);
  EXPECT_NEAR(z.covariance(0, 0), 2e-4 + st * st, 1e-15);
  EXPECT_NEAR(z.covariance(5, 5), 2e-4 + sr * sr, 1e-15);
  EXPECT_EQ(z.covariance(0, 1), 0.0);
  // Stereo chains use the visual drift.
  MeasurementChains v(o);
  v.extend(step(0.0, 0.1, 1.0, 0.0, SensorKind::Stereo), kKnown);
  v.close("stereo", 0.1, false);
  z = v.extend(step(0.1, 0.2, 1.0, 0.0, SensorKind::Stereo), kKnown);
  EXPECT_NEAR(z.covariance(0, 0), 2e-4 + std::pow(o.visual_drift_translation * 2.0, 2), 1e-15);
}

TEST(MeasurementChain, RefusedStepsAreComposed) {
  MeasurementChains c;
  c.extend(step(0.0, 0.1, 0.1), kKnown);
  c.close("lidar", 0.1, false);
  c.extend(step(0.1, 0.2, 0.1), kKnown);
  c.close("lidar", 0.2, true);  // one bad registration: the front-end's frame survives it
  SensorMeasurement z = c.extend(step(0.2, 0.3, 0.1), kKnown);
  EXPECT_EQ(z.t_start, 0.0);
  EXPECT_NEAR(z.pose.translation().x(), 0.3, 1e-12);
  for (double t = 0.3; t < 0.85; t += 0.1) {
    c.extend(step(t, t + 0.1, 0.1), kKnown);
    c.close("lidar", t + 0.1, true);  // however many: the consistency check judges the chain
  }
  z = c.extend(step(0.9, 1.0, 0.1), kKnown);
  EXPECT_EQ(z.t_start, 0.0);
  EXPECT_NEAR(z.pose.translation().x(), 1.0, 1e-12);
  EXPECT_EQ(c.links("lidar"), 10);
  // A refused first link restarts at once.
  MeasurementChains d;
  d.extend(step(0.0, 0.1, 0.1), kKnown);
  d.close("lidar", 0.1, true);
  EXPECT_EQ(d.extend(step(0.1, 0.2, 0.1), kKnown).t_start, 0.1);
}

TEST(MeasurementChain, GapsLongOrDegenerateStepsSpanAndLostAnchorsRestart) {
  ChainOptions o;
  o.span = 1.0;
  MeasurementChains c(o);
  c.extend(step(0.0, 0.1, 0.1), kKnown);
  c.close("lidar", 0.1, false);
  // A gap: the next step does not start where the last one ended.
  EXPECT_EQ(c.extend(step(0.3, 0.4, 0.1), kKnown).t_start, 0.3);
  c.close("lidar", 0.4, false);
  // A step bridging a dropout on the front-end's own guess is fused alone, then restarts.
  SensorMeasurement z = c.extend(step(0.4, 1.4, 1.0), kKnown);
  EXPECT_EQ(z.t_start, 0.4);
  EXPECT_EQ(c.links("lidar"), 1);
  c.close("lidar", 1.4, false);
  EXPECT_EQ(c.anchor("lidar"), 1.4);
  // An isolated degenerate step (not a lasting degeneracy) likewise.
  SensorMeasurement deg = step(1.4, 1.5, 0.1);
  deg.quality.degeneracy = 0.9;
  deg.quality.degenerate_direction = Vec3::UnitX();
  EXPECT_EQ(c.extend(deg, kKnown).t_start, 1.4);
  c.close("lidar", 1.5, false);
  EXPECT_EQ(c.anchor("lidar"), 1.5);
  // An inconsistent chain is dropped: the step it ended with starts the next one.
  c.extend(step(1.5, 1.6, 0.1), kKnown);
  c.close("lidar", 1.6, false);
  const SensorMeasurement last = step(1.6, 1.7, 0.1);
  EXPECT_EQ(c.extend(last, kKnown).t_start, 1.5);
  EXPECT_TRUE(c.consistent(35.9));
  EXPECT_FALSE(c.consistent(36.1));
  EXPECT_FALSE(c.consistent(NAN));
  c.restartWith(last);
  c.close("lidar", 1.7, false);
  EXPECT_EQ(c.anchor("lidar"), 1.6);
  EXPECT_EQ(c.links("lidar"), 1);
  // Past the span: restart at the step's start.
  double t = 1.7;
  for (; t < 2.45; t += 0.1) {  // up to 2.5: 0.9 s from the anchor
    c.extend(step(t, t + 0.1, 0.1), kKnown);
    c.close("lidar", t + 0.1, false);
  }
  EXPECT_EQ(c.anchor("lidar"), 1.6);
  EXPECT_NEAR(c.extend(step(t, t + 0.2, 0.1), kKnown).t_start, t, 1e-12);  // 1.1 s
  c.close("lidar", t + 0.2, false);
  // The anchor's pose was forgotten by the graph.
  t += 0.2;
  EXPECT_NEAR(c.extend(step(t, t + 0.1, 0.1), [](double) { return false; }).t_start, t, 1e-12);
  // reset() forgets the chain.
  c.reset("lidar");
  EXPECT_TRUE(std::isnan(c.anchor("lidar")));
  EXPECT_EQ(c.links("lidar"), 0);
}

TEST(MeasurementChain, DegenerateStepsAccumulateTheirVarianceAlongTheDirectionOnly) {
  ChainOptions o = withLidarDrift(0.0, 0.0, 0.0, 0.0);
  o.degenerate_min_run = 4;
  MeasurementChains c(o);
  // A corridor along the anchor's x axis; the first step turns the robot by 90 degrees, so
  // in the body frame at each step's end (the covariance's frame) the axis is body y.
  // (the first 3 flagged steps of the run are fused alone, the chain starts with the fourth)
  SensorMeasurement z;
  const double var_axis = 0.25, var = 1e-4;
  const auto degenerate = [&](int k) {
    SensorMeasurement m = step(0.1 * k, 0.1 * (k + 1), 0.1, k == 0 ? M_PI / 2 : 0.0);
    m.quality.degeneracy = 0.9;
    m.quality.degenerate_direction = k % 2 ? Vec3::UnitY() : Vec3(-Vec3::UnitY());  // sign-free
    m.covariance(1, 1) = var_axis;
    return m;
  };
  for (int k = 0; k < 3; ++k) {
    z = c.extend(degenerate(k), kKnown);
    c.close("lidar", z.t_end, false);
    EXPECT_EQ(z.t_start, 0.1 * k);
    EXPECT_EQ(c.anchor("lidar"), 0.1 * (k + 1)) << k;
  }
  for (int k = 3; k < 8; ++k) {
    z = c.extend(degenerate(k), kKnown);
    c.close("lidar", z.t_end, false);
  }
  EXPECT_NEAR(z.t_start, 0.3, 1e-12);
  EXPECT_EQ(c.links("lidar"), 5);
  // Along the axis (body y at the end): twice the last step's plus the five slips.
  EXPECT_NEAR(z.covariance(1, 1), 2.0 * var_axis + 5.0 * var_axis, 1e-9);
  // Across it (body x, z) only twice the step's: the walls keep the chain drift free there.
  EXPECT_NEAR(z.covariance(0, 0), 2.0 * var, 1e-9);
  EXPECT_NEAR(z.covariance(2, 2), 2.0 * var, 1e-9);
  EXPECT_NEAR(z.covariance(0, 1), 0.0, 1e-9);
  // A well-constrained step after them, 50 times more precise along the axis than the slip,
  // restarts the chain (SlipRestartsAtAPreciseStep), which forgets the slip.
  const SensorMeasurement good = step(0.8, 0.9, 0.1);
  z = c.extend(good, kKnown);
  EXPECT_NEAR(z.t_start, 0.8, 1e-12);
  EXPECT_EQ(c.links("lidar"), 1);
  EXPECT_NEAR(z.covariance(1, 1), var, 1e-12);
  // So does a reset.
  c.reset("lidar");
  z = c.extend(good, kKnown);
  c.close("lidar", 0.9, false);
  z = c.extend(step(0.9, 1.0, 0.1), kKnown);
  EXPECT_NEAR(z.covariance(1, 1), 2.0 * var, 1e-9);
  // A flagged step whose direction turned away from the run's starts a new run.
  c.reset("lidar");
  for (int k = 0; k < 5; ++k) c.extend(degenerate(k), kKnown), c.close("lidar", 0.1 * (k + 1), false);
  SensorMeasurement turned = degenerate(5);
  turned.quality.degenerate_direction = Vec3::UnitZ();
  EXPECT_NEAR(c.extend(turned, kKnown).t_start, 0.5, 1e-12);
  c.close("lidar", 0.6, false);
  EXPECT_NEAR(c.anchor("lidar"), 0.6, 1e-12);
}

TEST(MeasurementChain, SlipRestartsAtAPreciseStep) {
  // Five flagged steps along body y (variance 1e-3 each); the first is fused alone, the chain
  // starts at 0.1 s with four slips: variance 4e-3. An unflagged step restarts the chain when
  // the slip's standard deviation exceeds 3 times its own along y: with variance 1e-3 there
  // (ratio 2) it continues, with 1e-4 (ratio 6.3) it does not. A flagged step never restarts
  // it for the slip, and ratio 0 never does.
  const auto run = [](double ratio, double step_var_y, bool flag_last) {
    ChainOptions o;
    o.degenerate_min_run = 1;
    o.slip_restart_ratio = ratio;
    MeasurementChains c(o);
    for (int k = 0; k < 5; ++k) {
      SensorMeasurement m = step(0.1 * k, 0.1 * (k + 1), 0.1);
      m.quality.degeneracy = 0.9;
      m.quality.degenerate_direction = Vec3::UnitY();
      m.covariance(1, 1) = 1e-3;
      c.extend(m, kKnown);
      c.close("lidar", m.t_end, false);
    }
    SensorMeasurement last = step(0.5, 0.6, 0.1);
    last.covariance(1, 1) = step_var_y;
    if (flag_last) {
      last.quality.degeneracy = 0.9;
      last.quality.degenerate_direction = Vec3::UnitY();
    }
    return c.extend(last, kKnown).t_start;
  };
  EXPECT_NEAR(run(3.0, 1e-3, false), 0.1, 1e-12);
  EXPECT_NEAR(run(3.0, 1e-4, false), 0.5, 1e-12);
  EXPECT_NEAR(run(3.0, 1e-4, true), 0.1, 1e-12);
  EXPECT_NEAR(run(0.0, 1e-4, false), 0.1, 1e-12);
  ChainOptions bad;
  bad.slip_restart_ratio = -1.0;
  EXPECT_NE(bad.validate().find("slip_restart_ratio"), std::string::npos);
}

TEST(MeasurementChain, ARestartRepeatsTheStepWithoutCountingItTwice) {
  ChainOptions o;  // degenerate_min_run 2: the 2nd flagged step in a row starts chaining
  MeasurementChains c(o);
  c.extend(step(0.0, 0.1, 0.1), kKnown);
  c.close("lidar", 0.1, false);
  const auto flagged = [](double t0) {
    SensorMeasurement m = step(t0, t0 + 0.1, 0.1);
    m.quality.degeneracy = 0.9;
    m.quality.degenerate_direction = Vec3::UnitX();
    return m;
  };
  // The first flagged step, whose chain failed its consistency test: restarted with it, it is
  // still the first of its run, fused alone (the chain restarts at its end), not chained.
  const SensorMeasurement first = flagged(0.1);
  c.extend(first, kKnown);
  c.restartWith(first);
  c.close("lidar", 0.2, false);
  EXPECT_EQ(c.anchor("lidar"), 0.2) << "the restart counted the first flagged step twice";
  // The second one in a row is chained from there.
  EXPECT_EQ(c.extend(flagged(0.2), kKnown).t_start, 0.2);
  c.close("lidar", 0.3, false);
  EXPECT_EQ(c.anchor("lidar"), 0.2);
  EXPECT_EQ(c.links("lidar"), 1);
}

TEST(MeasurementChain, OnlyRelativeMapBasedMeasurementsAreChained) {
  MeasurementChains c;
  SensorMeasurement m = step(0.0, 0.1, 0.1);
  EXPECT_TRUE(c.chains(m));
  m.kind = SensorKind::Odometry;
  EXPECT_FALSE(c.chains(m));
  m.kind = SensorKind::Rgbd;
  EXPECT_TRUE(c.chains(m));
  m.absolute = true;
  EXPECT_FALSE(c.chains(m));
  ChainOptions off;
  off.span = 0.0;
  EXPECT_FALSE(MeasurementChains(off).chains(step(0.0, 0.1, 0.1)));
  ChainOptions bad;
  bad.max_step = 0.0;
  bad.max_degeneracy = 2.0;
  bad.lidar_drift_rotation = NAN;
  bad.lidar_drift_per_sigma = -0.1;
  bad.frame_anchor_scale = 0.0;
  const std::string why = bad.validate();
  EXPECT_NE(why.find("frame_anchor_scale"), std::string::npos);
  EXPECT_NE(why.find("max_step"), std::string::npos);
  EXPECT_NE(why.find("max_degeneracy"), std::string::npos);
  EXPECT_NE(why.find("lidar_drift_rotation"), std::string::npos);
  EXPECT_NE(why.find("lidar_drift_per_sigma"), std::string::npos);
  EXPECT_TRUE(ChainOptions().validate().empty());
}

TEST(MeasurementChain, ConsistencyLeavesTheTiltOut) {
  const Mat6 cov = Mat6::Identity() * 1e-4;  // 1 cm, 10 mrad
  const Mat3 level = Mat3::Identity();
  Vec6 nu = Vec6::Zero();
  // Roll and pitch disagreements do not count, however large.
  nu(3) = 0.05;
  nu(4) = -0.03;
  EXPECT_NEAR(untiltedMahalanobisSquared(nu, cov, level), 0.0, 1e-12);
  // Heading and position do, as in the full 6-dof distance.
  nu.setZero();
  nu(5) = 0.02;
  nu(0) = 0.01;
  EXPECT_NEAR(untiltedMahalanobisSquared(nu, cov, level), 5.0, 1e-9);
  EXPECT_NEAR(untiltedMahalanobisSquared(nu, cov, level), mahalanobisSquared(nu, cov), 1e-9);
  // The tilt is the world's: with the body rolled 90 degrees, a rotation about body y is a
  // heading error and one about body z a tilt.
  const Mat3 rolled = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  Vec6 about_y = Vec6::Zero();
  about_y(4) = 0.01;
  EXPECT_NEAR(untiltedMahalanobisSquared(about_y, cov, rolled), 1.0, 1e-9);
  Vec6 about_z = Vec6::Zero();
  about_z(5) = 0.01;
  EXPECT_NEAR(untiltedMahalanobisSquared(about_z, cov, rolled), 0.0, 1e-9);
  // A covariance that cannot be inverted or a non-finite innovation is never consistent.
  MeasurementChains chains;
  EXPECT_TRUE(std::isnan(untiltedMahalanobisSquared(nu, Mat6::Zero(), level)));
  EXPECT_FALSE(chains.consistent(untiltedMahalanobisSquared(nu, Mat6::Zero(), level)));
  nu(0) = NAN;
  EXPECT_TRUE(std::isnan(untiltedMahalanobisSquared(nu, cov, level)));
  EXPECT_FALSE(chains.consistent(untiltedMahalanobisSquared(nu, cov, level)));
}

TEST(MeasurementChain, WithFramesTheAnchorsErrorIsTheFirstLinksAndCountedOnce) {
  ChainOptions o = withLidarDrift(0.003, 0.0, 0.0, 0.0);  // fixed: the steps' sigmas differ here
  o.frames = true;
  MeasurementChains c(o);
  EXPECT_EQ(c.anchorCovariance("lidar"), Mat6::Zero()) << "no chain yet";
  SensorMeasurement first = step(0.0, 0.1, 0.1);
  first.covariance = Mat6::Identity() * 3e-4;
  c.extend(first, kKnown);
  c.close("lidar", 0.1, false);
  c.extend(step(0.1, 0.2, 0.1), kKnown);
  c.close("lidar", 0.2, false);
  const SensorMeasurement z = c.extend(step(0.2, 0.3, 0.1), kKnown);
  EXPECT_EQ(c.anchorCovariance("lidar"), Mat6::Identity() * 3e-4);
  // The step's own covariance (not twice it) plus the drift over 0.3 m.
  const double st = o.lidar_drift_translation * 0.3;
  EXPECT_NEAR(z.covariance(0, 0), 1e-4 + st * st, 1e-15);
  // A restart (the chain was inconsistent): the new chain's first link is its anchor's error.
  SensorMeasurement lone = step(0.2, 0.3, 0.1);
  lone.covariance = Mat6::Identity() * 5e-4;
  c.restartWith(lone);
  EXPECT_EQ(c.anchor("lidar"), 0.2);
  EXPECT_EQ(c.anchorCovariance("lidar"), Mat6::Identity() * 5e-4);
}

TEST(MeasurementChain, LidarDriftFollowsTheRegistrationsPrecision) {
  ChainOptions o = withLidarDrift(0.0, 0.0, 0.15, 0.03);
  // Two chains of ten 1 m steps, registered to 1 cm (a hall) and to 3 cm (a park): three
  // times the sigma, three times the drift over the same path.
  const auto chained = [&o](double sigma) {
    MeasurementChains c(o);
    SensorMeasurement z;
    for (int k = 0; k < 10; ++k) {
      SensorMeasurement m = step(0.1 * k, 0.1 * (k + 1), 1.0);
      m.covariance = Mat6::Identity() * sigma * sigma;
      z = c.extend(m, kKnown);
      c.close("lidar", m.t_end, false);
    }
    EXPECT_EQ(c.links("lidar"), 10);
    return std::make_pair(z.covariance(0, 0) - 2.0 * sigma * sigma, z.covariance(5, 5) - 2.0 * sigma * sigma);
  };
  const auto hall = chained(0.01), park = chained(0.03);
  EXPECT_NEAR(std::sqrt(hall.first), 0.15 * 0.01 * 10.0, 1e-12);
  EXPECT_NEAR(std::sqrt(hall.second), 0.03 * 0.01 * 10.0, 1e-12);
  EXPECT_NEAR(std::sqrt(park.first), 3.0 * std::sqrt(hall.first), 1e-12);
  EXPECT_NEAR(std::sqrt(park.second), 3.0 * std::sqrt(hall.second), 1e-12);

  // The largest eigenvalue (a degenerate direction's, whose slip the chain counts apart) does
  // not set the drift: a step 1 m uncertain along the corridor and 1 cm across drifts as the
  // hall's; the fixed rate is added to the part the sigma sets.
  o.lidar_drift_translation = 0.001;
  MeasurementChains c(o);
  SensorMeasurement z;
  for (int k = 0; k < 10; ++k) {
    SensorMeasurement m = step(0.1 * k, 0.1 * (k + 1), 1.0);
    m.covariance = Mat6::Identity() * 1e-4;
    m.covariance(0, 0) = 1.0;
    z = c.extend(m, kKnown);
    c.close("lidar", m.t_end, false);
  }
  EXPECT_NEAR(z.covariance(1, 1), 2e-4 + std::pow((0.001 + 0.15 * 0.01) * 10.0, 2), 1e-12);
  // Stereo chains keep their fixed rate.
  MeasurementChains v(o);
  v.extend(step(0.0, 0.1, 1.0, 0.0, SensorKind::Stereo), kKnown);
  v.close("stereo", 0.1, false);
  z = v.extend(step(0.1, 0.2, 1.0, 0.0, SensorKind::Stereo), kKnown);
  EXPECT_NEAR(z.covariance(0, 0), 2e-4 + std::pow(o.visual_drift_translation * 2.0, 2), 1e-15);
}
