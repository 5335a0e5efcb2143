// Tests of the relative pose error and the local drift series (core::eval).
#include "dynamic_fusion_slam/core/eval/rpe.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::eval;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Straight line along x, 0.125 m apart (exact in binary), `n` poses, 10 Hz.
Trajectory line(int n, double scale, double yaw_deg_per_m) {
  Trajectory t;
  for (int k = 0; k < n; ++k) {
    StampedPose p;
    p.t = 0.1 * k;
    const double x = 0.125 * k;
    p.pose = Pose3::Identity();
    p.pose.translation() = Vec3(scale * x, 0, 0);
    p.pose.linear() =
        Eigen::AngleAxisd(yaw_deg_per_m * x * kPi / 180.0, Vec3::UnitZ()).toRotationMatrix();
    t.push_back(p);
  }
  return t;
}

}  // namespace

TEST(EvalRpe, ConstantScaleDriftOnAStraightLine) {
  const Trajectory gt = line(81, 1.0, 0.0);   // 10 m
  const Trajectory est = line(81, 1.01, 0.0); // 1 % too long
  RpeOptions opt;
  opt.segment_lengths = {1.0, 2.0, 5.0, 20.0};
  const RpeResult r = computeRpe(gt, est, opt);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.segments.size(), 3u);
  ASSERT_EQ(r.skipped_lengths.size(), 1u);
  EXPECT_DOUBLE_EQ(r.skipped_lengths[0], 20.0);
  const double lengths[3] = {1.0, 2.0, 5.0};
  for (int s = 0; s < 3; ++s) {
    const RpeSegment& seg = r.segments[static_cast<std::size_t>(s)];
    EXPECT_DOUBLE_EQ(seg.length, lengths[s]);
    EXPECT_EQ(seg.pairs, static_cast<std::size_t>(81 - 8 * lengths[s]));
    EXPECT_NEAR(seg.translation_m.mean, 0.01 * lengths[s], 1e-12);
    EXPECT_NEAR(seg.translation_m.max, 0.01 * lengths[s], 1e-12);
    EXPECT_NEAR(seg.translation_pct.mean, 1.0, 1e-10);
    EXPECT_NEAR(seg.rotation_deg_per_m.max, 0.0, 1e-12);
  }
  EXPECT_NEAR(r.mean_translation_pct, 1.0, 1e-10);
}

TEST(EvalRpe, ConstantHeadingDriftGivesDegPerMetre) {
  const Trajectory gt = line(81, 1.0, 0.0);
  const Trajectory est = line(81, 1.0, 0.5);  // 0.5 deg/m yaw drift
  RpeOptions opt;
  opt.segment_lengths = {1.0, 4.0};
  const RpeResult r = computeRpe(gt, est, opt);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.segments.size(), 2u);
  EXPECT_NEAR(r.segments[0].rotation_deg.mean, 0.5, 1e-9);
  EXPECT_NEAR(r.segments[0].rotation_deg_per_m.mean, 0.5, 1e-9);
  EXPECT_NEAR(r.segments[1].rotation_deg.mean, 2.0, 1e-9);
  EXPECT_NEAR(r.segments[1].rotation_deg_per_m.max, 0.5, 1e-9);
  EXPECT_NEAR(r.mean_rotation_deg_per_m, 0.5, 1e-9);
}

TEST(EvalRpe, StepFramesThinsTheStartFrames) {
  RpeOptions opt;
  opt.segment_lengths = {1.0};
  opt.step_frames = 10;
  const RpeResult r = computeRpe(line(81, 1.0, 0.0), line(81, 1.01, 0.0), opt);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.segments[0].pairs, 8u);  // i = 0, 10, ..., 70 (i + 8 <= 80)
}

TEST(EvalRpe, FramesModeUsesTheGroundTruthPathLength) {
  RpeOptions opt;
  opt.mode = RpeMode::Frames;
  opt.delta_frames = 4;
  const RpeResult r = computeRpe(line(41, 1.0, 0.0), line(41, 1.02, 0.0), opt);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].pairs, 37u);
  EXPECT_DOUBLE_EQ(r.segments[0].length, 0.5);
  EXPECT_NEAR(r.segments[0].translation_m.mean, 0.01, 1e-12);
  EXPECT_NEAR(r.segments[0].translation_pct.mean, 2.0, 1e-10);
}

TEST(EvalRpe, StationaryGroundTruthHasNoPercentage) {
  Trajectory gt = line(20, 0.0, 0.0);
  Trajectory est = line(20, 0.0, 0.0);
  for (std::size_t k = 0; k < est.size(); ++k) est[k].pose.translation().y() = 0.001 * k;
  RpeOptions opt;
  opt.mode = RpeMode::Frames;
  opt.delta_frames = 5;
  const RpeResult r = computeRpe(gt, est, opt);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.segments[0].translation_m.mean, 0.005, 1e-12);
  EXPECT_EQ(r.segments[0].translation_pct.count, 0u);
  // distance mode on a stationary path: no segment fits
  const RpeResult d = computeRpe(gt, est);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.error.find("shorter than every segment"), std::string::npos);
}

TEST(EvalRpe, LocalDriftSeries) {
  const std::vector<double> e = localDriftSeries(line(20, 1.0, 0.0), line(20, 1.01, 0.0), 4);
  ASSERT_EQ(e.size(), 20u);
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(std::isnan(e[static_cast<std::size_t>(k)]));
  for (std::size_t k = 4; k < 20; ++k) EXPECT_NEAR(e[k], 0.01 * 0.5, 1e-12);
  EXPECT_TRUE(localDriftSeries(line(3, 1, 0), line(4, 1, 0), 1).empty());
  EXPECT_TRUE(localDriftSeries(line(3, 1, 0), line(3, 1, 0), 0).empty());
}

TEST(EvalRpe, BadInput) {
  EXPECT_NE(computeRpe(line(1, 1, 0), line(1, 1, 0)).error.find("at least 2"), std::string::npos);
  EXPECT_NE(computeRpe(line(5, 1, 0), line(4, 1, 0)).error.find("differ"), std::string::npos);
  RpeOptions bad;
  bad.segment_lengths = {1.0, -2.0};
  EXPECT_NE(computeRpe(line(5, 1, 0), line(5, 1, 0), bad).error.find("segment lengths"),
            std::string::npos);
  bad = RpeOptions();
  bad.mode = RpeMode::Frames;
  bad.delta_frames = 0;
  EXPECT_FALSE(bad.validate().empty());
  bad.delta_frames = 10;
  EXPECT_FALSE(computeRpe(line(5, 1, 0), line(5, 1, 0), bad).ok);  // fewer than delta + 1
  bad = RpeOptions();
  bad.segment_lengths.clear();
  EXPECT_FALSE(bad.validate().empty());
}

TEST(EvalRpe, PathLengths) {
  const std::vector<double> d = pathLengths(line(5, 2.0, 0.0));
  ASSERT_EQ(d.size(), 5u);
  EXPECT_DOUBLE_EQ(d[4], 1.0);
  EXPECT_TRUE(pathLengths(Trajectory()).empty());
}
