// The visual front-end on real EuRoC V1_01 stereo (first 40 frames, raw distorted images with
// their own calibration), against the EuRoC ground truth.
#include "dynamic_fusion_slam/core/visual/visual_odometry.h"

#include "euroc_loader.h"
#include "test_data.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>

namespace v = dynamic_fusion_slam::core::visual;
using dynamic_fusion_slam::core::Pose3;

namespace {

constexpr const char* kDir = "euroc_v1_01_micro";
/// Stated minimum: features tracked from the previous frame in every one of frames 2..40.
constexpr int kMinTrackedPerFrame = 80;

struct EurocRun {
  std::vector<v::VisualOdometryResult> results;
  Pose3 est_b0_bn = Pose3::Identity();
  double t0 = 0.0, tn = 0.0;
};

bool runEuroc(EurocRun* run, std::string* why) {
  dfs_test::euroc::Dataset ds;
  if (!dfs_test::euroc::load(dfs_test::dataPath(kDir), &ds, why)) return false;
  v::StereoRig rig;
  // T_right_left = T_S1_B * T_B_S0 (points of cam0 into cam1).
  const Pose3 T_c1_c0 = ds.cam1.T_BS.inverse() * ds.cam0.T_BS;
  if (!rig.configureFromRaw(ds.cam0.calib, ds.cam1.calib, T_c1_c0, why)) return false;
  v::VisualOdometryOptions opt;
  opt.sensor_id = "euroc_stereo";
  opt.T_body_camera = ds.cam0.T_BS;
  v::VisualOdometry vo(opt);
  if (!vo.setStereoRig(rig, why)) return false;
  const std::size_t n = std::min(ds.cam0.frames.size(), ds.cam1.frames.size());
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Mat l = cv::imread(ds.cam0.frames[i].path, cv::IMREAD_UNCHANGED);
    const cv::Mat r = cv::imread(ds.cam1.frames[i].path, cv::IMREAD_UNCHANGED);
    v::VisualOdometryResult res = vo.processStereo(ds.cam0.frames[i].t, l, r);
    if (res.measurement.valid) run->est_b0_bn = run->est_b0_bn * res.measurement.pose;
    run->results.push_back(res);
  }
  run->t0 = ds.cam0.frames.front().t;
  run->tn = ds.cam0.frames[n - 1].t;
  return true;
}

}  // namespace

TEST(VisualEuroc, TracksDepthAndMotionAgainstGroundTruth) {
  DFS_REQUIRE_DATA(kDir);
  EurocRun run;
  std::string why;
  ASSERT_TRUE(runEuroc(&run, &why)) << why;
  ASSERT_EQ(run.results.size(), 40u);

  int min_tracked = 1 << 30, valid = 0, keyframes = 0;
  double sum_tracked = 0.0;
  for (std::size_t i = 0; i < run.results.size(); ++i) {
    const v::VisualOdometryResult& r = run.results[i];
    const auto& q = r.measurement.quality;
    std::printf("frame %2zu valid %d kf %d feat %3d tracked %3d inl %.2f rms %.2f px lm %3d "
                "depth %.2f m H %.1f bits mean %.1f blur %.0f cov %.2f cond %.0f  %s\n",
                i, r.measurement.valid, r.keyframe, q.feature_count, q.tracked_count,
                q.inlier_ratio, q.residual_rms, r.landmark_count, r.median_depth_m, q.entropy,
                q.illumination_mean, q.blur, q.coverage, r.motion.condition, r.reason.c_str());
    EXPECT_FALSE(q.frozen);
    EXPECT_GT(q.entropy, v::kMinEntropyBits);
    EXPECT_GT(q.illumination_mean, v::kMinIlluminationMean);
    EXPECT_GT(q.blur, v::kMinBlurVariance);
    EXPECT_GT(q.coverage, v::kMinFeatureCoverage);
    if (i == 0) continue;
    EXPECT_TRUE(r.measurement.valid) << "frame " << i << ": " << r.reason;
    valid += r.measurement.valid ? 1 : 0;
    keyframes += r.keyframe ? 1 : 0;
    min_tracked = std::min(min_tracked, q.tracked_count);
    sum_tracked += q.tracked_count;
    EXPECT_LT(q.residual_rms, 1.0);
  }
  std::printf("valid %d/39, keyframes after the first %d, tracked per frame: min %d mean %.1f\n",
              valid, keyframes, min_tracked, sum_tracked / 39.0);
  EXPECT_GE(min_tracked, kMinTrackedPerFrame);

  // Stereo depth plausible for the Vicon room.
  const double depth = run.results.front().median_depth_m;
  std::printf("median stereo depth of the first keyframe %.2f m (%d landmarks)\n", depth,
              run.results.front().landmark_count);
  EXPECT_GT(depth, 1.0);
  EXPECT_LT(depth, 8.0);
  EXPECT_GE(run.results.front().landmark_count, 100);

  // Motion over the window against the ground truth (body frame).
  dfs_test::euroc::Dataset ds;
  ASSERT_TRUE(dfs_test::euroc::load(dfs_test::dataPath(kDir), &ds, &why)) << why;
  Pose3 g0, gn;
  ASSERT_TRUE(dfs_test::euroc::interpolate(ds.groundtruth, run.t0, &g0));
  ASSERT_TRUE(dfs_test::euroc::interpolate(ds.groundtruth, run.tn, &gn));
  const Pose3 gt = g0.inverse() * gn;
  const Pose3 err = gt.inverse() * run.est_b0_bn;
  const double dt = err.translation().norm();
  const double dr = Eigen::AngleAxisd(err.linear()).angle() * 180.0 / M_PI;
  std::printf("ground truth motion %.4f m %.3f deg; estimated %.4f m %.3f deg; error %.4f m "
              "%.3f deg\n",
              gt.translation().norm(), Eigen::AngleAxisd(gt.linear()).angle() * 180.0 / M_PI,
              run.est_b0_bn.translation().norm(),
              Eigen::AngleAxisd(run.est_b0_bn.linear()).angle() * 180.0 / M_PI, dt, dr);
  EXPECT_LT(dt, 0.05);
  EXPECT_LT(dr, 2.0);
}
