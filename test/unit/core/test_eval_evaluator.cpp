// Tests of the whole evaluation pipeline (core::eval): synthetic fault scenario, bad input,
// and real EuRoC ground truth perturbed by a known rigid/similarity transform and noise.
#include "dynamic_fusion_slam/core/eval/evaluator.h"
#include "dynamic_fusion_slam/core/eval/report.h"
#include "dynamic_fusion_slam/core/eval/tum_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "test_data.h"

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::eval;

namespace {

/// A 20 Hz ground truth on a circle of radius 5 m, 10 s, heading along the tangent.
Trajectory circle() {
  Trajectory gt;
  for (int k = 0; k <= 200; ++k) {
    StampedPose p;
    p.t = 100.0 + 0.05 * k;
    const double a = 0.1 * 0.05 * k;
    p.pose = Pose3::Identity();
    p.pose.translation() = Vec3(5.0 * std::cos(a), 5.0 * std::sin(a), 0.1 * std::sin(3 * a));
    p.pose.linear() = Eigen::AngleAxisd(a + 1.5707963267948966, Vec3::UnitZ()).toRotationMatrix();
    gt.push_back(p);
  }
  return gt;
}

/**
 * The real-data perturbation: est = T_est_gt * (gt with scale and per-axis Gaussian noise of
 * sigma_axis on the positions, seeded), rotations rotated by T_est_gt.
 */
Trajectory perturb(const Trajectory& gt, const Pose3& T_est_gt, double scale, double sigma_axis,
                   unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma_axis);
  Trajectory est = gt;
  for (StampedPose& p : est) {
    const Vec3 noisy = p.pose.translation() + Vec3(n(rng), n(rng), n(rng));
    Pose3 q = Pose3::Identity();
    q.linear() = T_est_gt.linear() * p.pose.linear();
    q.translation() = scale * (T_est_gt * noisy);
    p.pose = q;
  }
  return est;
}

Pose3 someTransform() {
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Vec3(0.3, -1.0, 0.4).normalized()).toRotationMatrix();
  T.translation() = Vec3(-4.0, 12.5, 0.75);
  return T;
}

/// The synthetic tests' estimates are in the ground truth's frame: no alignment.
EvaluationOptions unaligned() {
  EvaluationOptions o;
  o.alignment = AlignmentMode::None;
  return o;
}

/// The estimate slides 0.5 m up over frames 100..120 (linearly) and keeps that offset.
Trajectory slideUp(const Trajectory& gt) {
  Trajectory est = gt;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const double u = std::min(1.0, std::max(0.0, (static_cast<double>(k) - 100.0) / 20.0));
    est[k].pose.translation() += Vec3(0.0, 0.0, 0.5 * u);
  }
  return est;
}

/// The estimate slides 0.5 m up over frames 40..60, then jitters by 0, 2, 4 cm (period 3
/// frames) for good.
Trajectory slideThenJitter(const Trajectory& gt) {
  Trajectory est = gt;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const double kk = static_cast<double>(k);
    const double z = k <= 60 ? 0.5 * std::min(1.0, std::max(0.0, (kk - 40.0) / 20.0))
                             : 0.5 + 0.02 * static_cast<double>(k % 3);
    est[k].pose.translation() += Vec3(0.0, 0.0, z);
  }
  return est;
}

}  // namespace

TEST(EvalEvaluator, PerfectEstimateScoresOne) {
  const Trajectory gt = circle();
  const EvaluationReport r = evaluate(gt, perturb(gt, someTransform(), 1.0, 0.0, 1), {}, nullptr);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.matched, 201u);
  EXPECT_LT(r.ate.translation.rmse, 1e-9);
  EXPECT_LT(r.ate.rotation_deg.max, 1e-6);
  EXPECT_DOUBLE_EQ(r.tracking.rate, 1.0);
  EXPECT_NEAR(r.ati, 1.0, 1e-9);
  EXPECT_TRUE(std::isnan(r.fts));
  EXPECT_FALSE(r.has_ici);
  ASSERT_TRUE(r.rpe.ok);
  EXPECT_LT(r.rpe.mean_translation_pct, 1e-7);
}

TEST(EvalEvaluator, FaultWithDriftRecoversAfterTheDriftWindow) {
  // Frames k = 0..200 at 20 Hz. Over frames 100..120 the estimate slides 0.5 m up (linearly)
  // and keeps that offset afterwards. Fault window [104.99, 106.01] s: the first post-fault
  // frame is k = 121; the 10-frame local drift |offset_k - offset_(k-10)| is 0 from k = 130 on,
  // so recovery = 130 - 121 = 9 frames; tracking within [t0, t1 + 40 * 0.05 s] is 1 and
  // FTS = 1 * (1 - 9/40).
  const Trajectory gt = circle();
  const Trajectory est = slideUp(gt);
  const FaultWindow w{104.99, 106.01};
  const EvaluationOptions opt = unaligned();
  const EvaluationReport r = evaluate(gt, est, {w}, nullptr, opt);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.faults.size(), 1u);
  ASSERT_TRUE(r.faults[0].recovery.ok) << r.faults[0].recovery.error;
  EXPECT_EQ(r.faults[0].recovery.recovery_frames, 9);
  EXPECT_NEAR(r.frame_period, 0.05, 1e-9);
  EXPECT_DOUBLE_EQ(r.faults[0].tracking_within.rate, 1.0);
  EXPECT_NEAR(r.fts, 1.0 - 9.0 / 40.0, 1e-12);

  // Remove the estimates of frames 101..119: a gap from frame 100 to frame 120 (1 s).
  Trajectory gap;
  for (std::size_t k = 0; k < est.size(); ++k) {
    if (k <= 100 || k >= 120) gap.push_back(est[k]);
  }
  const EvaluationReport g = evaluate(gt, gap, {w}, nullptr, opt);
  ASSERT_TRUE(g.ok) << g.error;
  const double lost = gt[120].t - gt[100].t;
  EXPECT_NEAR(g.faults[0].tracking_within.rate, 1.0 - lost / (106.01 + 40 * 0.05 - 104.99),
              1e-9);
  EXPECT_NEAR(g.tracking.rate, 1.0 - lost / (gt.back().t - gt.front().t), 1e-12);
  EXPECT_NEAR(g.tracking.rate, 0.9, 1e-9);
  EXPECT_FALSE(formatReportTable(g).empty());
  EXPECT_NE(reportToJson(g).find("\"fts\": "), std::string::npos);
}

TEST(EvalEvaluator, ReferenceOfAFaultLeavesOutAnEarlierFaultThatNeverRecovered) {
  // Frames k = 0..200 at 20 Hz. Fault A [101.99, 103.01] (frames 40..60): the estimate slides
  // 0.5 m up, then jitters by 0, 2, 4 cm (period 3 frames) for good, so the 10-frame drift is
  // 2 or 4 cm from frame 71 on: A never recovers. Fault B [105.99, 107.01] (frames 120..140):
  // its reference is the frames before A (10..39, drift 0; the first 10 have none), not the
  // jitter after A, so its envelope is the 1 mm margin and B does not recover either.
  const Trajectory gt = circle();
  const Trajectory est = slideThenJitter(gt);
  const FaultWindow a{101.99, 103.01}, b{105.99, 107.01};
  const EvaluationOptions opt = unaligned();
  const EvaluationReport r = evaluate(gt, est, {b, a}, nullptr, opt);  // any order
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.faults.size(), 2u);
  const RecoveryResult& ra = r.faults[1].recovery;
  const RecoveryResult& rb = r.faults[0].recovery;
  ASSERT_TRUE(ra.ok) << ra.error;
  ASSERT_TRUE(rb.ok) << rb.error;
  EXPECT_EQ(ra.recovery_frames, -1);
  EXPECT_EQ(ra.pre_frames, 30u);
  EXPECT_EQ(rb.pre_frames, 30u);
  EXPECT_NEAR(rb.pre_mean, 0.0, 1e-9);
  EXPECT_NEAR(rb.envelope, 1e-3, 1e-9);
  EXPECT_EQ(rb.excluded_frames, 80u);  // frames 40..119
  EXPECT_EQ(rb.recovery_frames, -1);
}

TEST(EvalEvaluator, RecoveryAgainstAControlRun) {
  // The drift of FaultWithDriftRecoversAfterTheDriftWindow: 9 frames against the envelope. A
  // control run with the same drift makes every post-fault frame normal (0 frames); a perfect
  // control run (no drift) makes it 9 frames again.
  const Trajectory gt = circle();
  const Trajectory est = slideUp(gt);
  const FaultWindow w{104.99, 106.01};
  const EvaluationOptions opt = unaligned();
  const EvaluationReport own = evaluate(gt, est, {w}, nullptr, opt);
  ASSERT_TRUE(own.ok) << own.error;
  EXPECT_FALSE(own.faults[0].has_control);
  ASSERT_EQ(own.drift.stamps.size(), 201u);
  const EvaluationReport same = evaluate(gt, est, {w}, nullptr, opt, &own.drift);
  ASSERT_TRUE(same.ok) << same.error;
  ASSERT_TRUE(same.faults[0].has_control);
  ASSERT_TRUE(same.faults[0].recovery_vs_control.ok) << same.faults[0].recovery_vs_control.error;
  EXPECT_EQ(same.faults[0].recovery_vs_control.recovery_frames, 0);
  EXPECT_EQ(same.faults[0].recovery.recovery_frames, 9);
  const EvaluationReport perfect = evaluate(gt, gt, {w}, nullptr, opt);
  const EvaluationReport vs_perfect = evaluate(gt, est, {w}, nullptr, opt, &perfect.drift);
  EXPECT_EQ(vs_perfect.faults[0].recovery_vs_control.recovery_frames, 9);
}

TEST(EvalEvaluator, AgainstAControlAnEarlierFaultStaysOutUntilItRecoveredByThatCount) {
  // ReferenceOfAFaultLeavesOutAnEarlierFaultThatNeverRecovered against a perfect control run:
  // A never recovers by that count either, so B's statistics leave out every frame after A.
  const Trajectory gt = circle();
  const Trajectory est = slideThenJitter(gt);
  const FaultWindow a{101.99, 103.01}, b{105.99, 107.01};
  const EvaluationOptions opt = unaligned();
  const EvaluationReport perfect = evaluate(gt, gt, {a}, nullptr, opt);
  ASSERT_TRUE(perfect.ok) << perfect.error;
  const EvaluationReport r = evaluate(gt, est, {b, a}, nullptr, opt, &perfect.drift);
  ASSERT_TRUE(r.ok) << r.error;
  const RecoveryResult& ra = r.faults[1].recovery_vs_control;
  const RecoveryResult& rb = r.faults[0].recovery_vs_control;
  ASSERT_TRUE(ra.ok) << ra.error;
  ASSERT_TRUE(rb.ok) << rb.error;
  EXPECT_EQ(ra.recovery_frames, -1);
  EXPECT_EQ(rb.pre_frames, 30u);
  EXPECT_EQ(rb.excluded_frames, 80u);  // frames 40..119
  EXPECT_EQ(rb.recovery_frames, -1);
}

TEST(EvalEvaluator, BadInputFailsWithAClearError) {
  const Trajectory gt = circle();
  EXPECT_NE(evaluate(gt, Trajectory(), {}, nullptr).error.find("estimate is empty"),
            std::string::npos);
  EXPECT_NE(evaluate(Trajectory(), gt, {}, nullptr).error.find("ground truth is empty"),
            std::string::npos);
  const Trajectory one(gt.begin(), gt.begin() + 1);
  const EvaluationReport r1 = evaluate(gt, one, {}, nullptr);
  EXPECT_FALSE(r1.ok);
  EXPECT_NE(r1.error.find("at least 3"), std::string::npos) << r1.error;
  EvaluationOptions none;
  none.alignment = AlignmentMode::None;
  const EvaluationReport r1n = evaluate(gt, one, {}, nullptr, none);
  EXPECT_TRUE(r1n.ok) << r1n.error;  // one pose, no alignment: ATE only, RPE a warning
  EXPECT_FALSE(r1n.rpe.ok);
  EXPECT_FALSE(r1n.warnings.empty());
  Trajectory later = gt;
  for (StampedPose& p : later) p.t += 1000.0;
  EXPECT_NE(evaluate(gt, later, {}, nullptr).error.find("no overlap"), std::string::npos);
  Trajectory unsorted = gt;
  std::swap(unsorted[3], unsorted[4]);
  EXPECT_FALSE(evaluate(gt, unsorted, {}, nullptr).ok);
  EvaluationOptions bad;
  bad.gap_threshold = std::nan("");
  EXPECT_NE(evaluate(gt, gt, {}, nullptr, bad).error.find("gap_threshold"), std::string::npos);
  EXPECT_NE(formatReportTable(evaluate(gt, later, {}, nullptr)).find("evaluation failed"),
            std::string::npos);
}

TEST(EvalEvaluator, EurocGroundTruthPerturbedGivesOneCentimetre) {
  DFS_REQUIRE_DATA("euroc_v1_01_micro/groundtruth_tum.txt");
  const TumReadResult in = readTumFile(dfs_test::dataPath("euroc_v1_01_micro/groundtruth_tum.txt"));
  ASSERT_TRUE(in.ok) << in.error;
  const Trajectory& gt = in.trajectory;
  ASSERT_GT(gt.size(), 2000u);
  // per-axis sigma 1 cm / sqrt(3): the expected 3D error RMS is 1 cm
  const double sigma_axis = 0.01 / std::sqrt(3.0);
  const Trajectory est = perturb(gt, someTransform(), 1.0, sigma_axis, 2024);

  // the estimator's own covariance is the true one: NEES ~ chi2(3), ICI ~ 0.9973
  std::vector<StampedCovariance> covs;
  for (const StampedPose& p : est) {
    StampedCovariance c;
    c.t = p.t;
    c.covariance = sigma_axis * sigma_axis * Mat3::Identity();
    covs.push_back(c);
  }
  // round trip through the file formats as the command does
  std::stringstream ss;
  writeTum(ss, est);
  const TumReadResult back = readTum(ss);
  ASSERT_TRUE(back.ok);
  const EvaluationReport r = evaluate(gt, back.trajectory, {}, &covs);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.matched, gt.size());
  EXPECT_NEAR(r.ate.translation.rmse, 0.01, 0.0005);
  EXPECT_NEAR(r.ate.translation.mean, 0.01 * 0.921, 0.0005);  // chi(3) mean = 0.921 * RMS
  // rotations were not perturbed: only the alignment's rotation error (from noisy positions)
  EXPECT_LT(r.ate.rotation_deg.max, 0.05);
  const Pose3 expected = someTransform().inverse(Eigen::Isometry);
  EXPECT_LT((r.alignment.rotation - expected.linear()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((r.alignment.translation - expected.translation()).norm(), 5e-3);
  EXPECT_DOUBLE_EQ(r.tracking.rate, 1.0);
  ASSERT_TRUE(r.ici.ok) << r.ici.error;
  EXPECT_NEAR(r.ici.ici, 0.9973, 0.004);
  EXPECT_NEAR(r.ici.mean_nees, 3.0, 0.2);
  EXPECT_GT(r.path_length, 10.0);
  EXPECT_NEAR(r.ati, std::exp(-r.ate.translation.rmse / (0.01 * r.path_length)), 1e-12);

  // Sim(3): the estimate at scale 0.4; the alignment recovers 2.5 and the error stays 1 cm
  const Trajectory est_s = perturb(gt, someTransform(), 0.4, sigma_axis, 77);
  EvaluationOptions sim;
  sim.alignment = AlignmentMode::Sim3;
  const EvaluationReport rs = evaluate(gt, est_s, {}, nullptr, sim);
  ASSERT_TRUE(rs.ok) << rs.error;
  EXPECT_NEAR(rs.alignment.scale, 2.5, 2.5e-3);
  EXPECT_NEAR(rs.ate.translation.rmse, 0.01, 0.0005);
  std::cout << "[ figures  ] EuRoC V1_01 gt (" << gt.size() << " poses) + 1 cm noise: SE3 ATE RMSE "
            << r.ate.translation.rmse << " m, ICI " << r.ici.ici << ", mean NEES "
            << r.ici.mean_nees << "; Sim3 (scale 0.4) ATE RMSE " << rs.ate.translation.rmse
            << " m, scale " << rs.alignment.scale << "\n";
  const EvaluationReport rse3 = evaluate(gt, est_s, {}, nullptr);
  EXPECT_GT(rse3.ate.translation.rmse, 0.1);  // SE(3) cannot absorb the scale
}
