// Tests of the absolute trajectory error (core::eval) against hand-computed values.
#include "dynamic_fusion_slam/core/eval/alignment.h"
#include "dynamic_fusion_slam/core/eval/ate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::eval;

namespace {

constexpr double kPi = 3.14159265358979323846;

Pose3 rigid(const Mat3& R, const Vec3& t) {
  Pose3 p = Pose3::Identity();
  p.linear() = R;
  p.translation() = t;
  return p;
}

/**
 * Ground truth visiting each of n random poses twice (stamps 2k, 2k+1) and an estimate in a
 * frame moved by T_est_gt whose positions carry +n_k on the first visit and -n_k on the
 * second. The noise then has zero mean and zero cross-covariance with the positions, so the
 * Umeyama alignment is exactly T_gt_est and the error of pose k is exactly ||n_k||.
 * ||n_k|| cycles through 0.01, 0.02, 0.03 m; the rotation error of pose k is delta_k deg.
 */
void makePair(Trajectory* gt, Trajectory* est, const Pose3& T_est_gt, int n,
              std::vector<double>* rot_err_deg) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const Mat3 R = Eigen::AngleAxisd(u(rng), Vec3(g(rng), g(rng), g(rng)).normalized())
                       .toRotationMatrix();
    const Vec3 p(u(rng), u(rng), u(rng));
    const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
    const Vec3 noise = 0.01 * (k % 3 + 1) * dir;
    for (int visit = 0; visit < 2; ++visit) {
      StampedPose a, b;
      a.t = b.t = 2.0 * k + visit;
      a.pose = rigid(R, p);
      const double delta_deg = 0.5 * (k % 4);
      const Mat3 Rerr = Eigen::AngleAxisd(delta_deg * kPi / 180.0, dir).toRotationMatrix();
      const Vec3 noisy = p + (visit == 0 ? noise : Vec3(-noise));
      b.pose = T_est_gt * rigid(R * Rerr, noisy);
      gt->push_back(a);
      est->push_back(b);
      rot_err_deg->push_back(delta_deg);
    }
  }
}

}  // namespace

TEST(EvalAte, KnownRigidTransformAndKnownNoiseGiveExactAte) {
  const Pose3 T_est_gt =
      rigid(Eigen::AngleAxisd(1.1, Vec3(1, -2, 0.5).normalized()).toRotationMatrix(),
            Vec3(10.0, -3.0, 2.5));
  Trajectory gt, est;
  std::vector<double> rot;
  makePair(&gt, &est, T_est_gt, 60, &rot);

  const Alignment a = alignTrajectories(gt, est, AlignmentMode::SE3);
  ASSERT_TRUE(a.ok) << a.error;
  const Pose3 T_gt_est = T_est_gt.inverse(Eigen::Isometry);
  EXPECT_LT((a.rotation - T_gt_est.linear()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((a.translation - T_gt_est.translation()).cwiseAbs().maxCoeff(), 1e-9);

  const AteResult r = computeAte(gt, est, a);
  ASSERT_TRUE(r.ok) << r.error;
  // norms 1, 2, 3 cm in equal shares
  EXPECT_NEAR(r.translation.rmse, 0.01 * std::sqrt(14.0 / 3.0), 1e-9);
  EXPECT_NEAR(r.translation.mean, 0.02, 1e-9);
  EXPECT_NEAR(r.translation.median, 0.02, 1e-9);
  EXPECT_NEAR(r.translation.max, 0.03, 1e-9);
  EXPECT_NEAR(r.translation.min, 0.01, 1e-9);
  EXPECT_NEAR(r.translation.std, 0.01 * std::sqrt(2.0 / 3.0), 1e-9);
  EXPECT_EQ(r.translation.count, 120u);
  // rotation errors 0, 0.5, 1.0, 1.5 deg in equal shares
  EXPECT_NEAR(r.rotation_deg.mean, 0.75, 1e-7);
  EXPECT_NEAR(r.rotation_deg.max, 1.5, 1e-7);
  EXPECT_NEAR(r.rotation_deg.rmse, std::sqrt((0.25 + 1.0 + 2.25) / 4.0), 1e-7);
  for (std::size_t k = 0; k < rot.size(); ++k) EXPECT_NEAR(r.rotation_errors_deg[k], rot[k], 1e-7);
}

TEST(EvalAte, NoAlignmentMeasuresTheRawOffset) {
  Trajectory gt(4), est(4);
  for (int k = 0; k < 4; ++k) {
    gt[k].t = est[k].t = k;
    gt[k].pose = rigid(Mat3::Identity(), Vec3(k, 0, 0));
    est[k].pose = rigid(Mat3::Identity(), Vec3(k, 0, 0) + Vec3(0, 3.0, 4.0));
  }
  const AteResult none = computeAte(gt, est, alignTrajectories(gt, est, AlignmentMode::None));
  ASSERT_TRUE(none.ok);
  EXPECT_DOUBLE_EQ(none.translation.rmse, 5.0);
  EXPECT_DOUBLE_EQ(none.translation.std, 0.0);
  const AteResult first =
      computeAte(gt, est, alignTrajectories(gt, est, AlignmentMode::FirstPose));
  ASSERT_TRUE(first.ok);
  EXPECT_NEAR(first.translation.max, 0.0, 1e-12);
}

TEST(EvalAte, Sim3AlignmentRemovesAScale) {
  Trajectory gt, est;
  std::vector<double> rot;
  const Pose3 T = rigid(Eigen::AngleAxisd(0.3, Vec3::UnitY()).toRotationMatrix(), Vec3(1, 2, 3));
  makePair(&gt, &est, T, 30, &rot);
  // remove the noise and scale the estimate by 0.25 about its origin
  for (std::size_t k = 0; k < gt.size(); ++k) {
    est[k].pose.translation() = 0.25 * (T * gt[k].pose.translation());
  }
  const Alignment a = alignTrajectories(gt, est, AlignmentMode::Sim3);
  ASSERT_TRUE(a.ok);
  EXPECT_NEAR(a.scale, 4.0, 1e-9);
  const AteResult r = computeAte(gt, est, a);
  EXPECT_LT(r.translation.max, 1e-9);
  const AteResult se3 = computeAte(gt, est, alignTrajectories(gt, est, AlignmentMode::SE3));
  EXPECT_GT(se3.translation.rmse, 1.0);  // without the scale the error is large
}

TEST(EvalAte, StatsOfHandValues) {
  const ErrorStats s = computeStats({3.0, 1.0, 4.0, 1.0, 5.0, std::nan(""), 9.0});
  EXPECT_EQ(s.count, 6u);
  EXPECT_DOUBLE_EQ(s.mean, 23.0 / 6.0);
  EXPECT_DOUBLE_EQ(s.median, 3.5);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 9.0);
  EXPECT_NEAR(s.rmse, std::sqrt(133.0 / 6.0), 1e-12);
  const double m = 23.0 / 6.0;
  const double var = (std::pow(3 - m, 2) + 2 * std::pow(1 - m, 2) + std::pow(4 - m, 2) +
                      std::pow(5 - m, 2) + std::pow(9 - m, 2)) / 6.0;
  EXPECT_NEAR(s.std, std::sqrt(var), 1e-12);
  EXPECT_EQ(computeStats({}).count, 0u);
}

TEST(EvalAte, RotationAngleIsAccurateEverywhere) {
  for (double angle : {0.0, 1e-9, 1e-4, 0.5, 2.0, kPi - 1e-6, kPi}) {
    const Mat3 R = Eigen::AngleAxisd(angle, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    EXPECT_NEAR(rotationAngle(R), angle, 1e-9) << angle;
  }
}

TEST(EvalAte, BadInput) {
  Alignment ok;
  ok.ok = true;
  EXPECT_NE(computeAte(Trajectory(), Trajectory(), ok).error.find("no matched"), std::string::npos);
  EXPECT_NE(computeAte(Trajectory(2), Trajectory(3), ok).error.find("differ"), std::string::npos);
  Alignment failed;
  failed.error = "boom";
  EXPECT_NE(computeAte(Trajectory(2), Trajectory(2), failed).error.find("boom"), std::string::npos);
  // a single pose with no alignment works
  const AteResult one = computeAte(Trajectory(1), Trajectory(1), ok);
  EXPECT_TRUE(one.ok);
  EXPECT_DOUBLE_EQ(one.translation.rmse, 0.0);
}
