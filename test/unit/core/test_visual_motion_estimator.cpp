// PnP RANSAC + Ceres refinement: accuracy, outlier rejection, covariance consistency and the
// well-conditioning check.
#include "dynamic_fusion_slam/core/visual/motion_estimator.h"

#include "test_visual_synthetic.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

namespace v = dynamic_fusion_slam::core::visual;
namespace vs = dfs_test::visual_synth;
using dynamic_fusion_slam::core::Mat6;
using dynamic_fusion_slam::core::Pose3;
using dynamic_fusion_slam::core::Vec3;
using dynamic_fusion_slam::core::Vec6;

namespace {

struct Problem {
  std::vector<Vec3> pts;
  std::vector<cv::Point2f> px;
  std::vector<bool> outlier;
};

Problem makeProblem(const Pose3& T_ref_cur, double noise_px, double outlier_share, unsigned seed,
                    double u_max = 640, double v_max = 480) {
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uu(10, u_max - 10), vv(10, v_max - 10), zz(1.5, 8.0),
      unit(0, 1);
  std::normal_distribution<double> n(0.0, noise_px);
  Problem p;
  const Pose3 T_cur_ref = T_ref_cur.inverse();
  while (p.pts.size() < 200) {
    // Point seen at (u, v, z) in the current frame.
    const Vec3 pc = K.backProject(uu(rng), vv(rng), zz(rng));
    const Vec3 pr = T_ref_cur * pc;
    if (pr.z() < 0.5) continue;
    cv::Point2d px = K.project(pc);
    const bool out = unit(rng) < outlier_share;
    if (out) px += cv::Point2d(20 + 30 * unit(rng), -25 + 50 * unit(rng));
    p.pts.push_back(pr);
    p.px.emplace_back(static_cast<float>(px.x + n(rng)), static_cast<float>(px.y + n(rng)));
    p.outlier.push_back(out);
  }
  (void)T_cur_ref;
  return p;
}

Vec6 errorVector(const Pose3& truth, const Pose3& est) {
  const Pose3 E = truth.inverse() * est;  // right perturbation
  const Eigen::AngleAxisd aa(E.linear());
  Vec6 e;
  e.head<3>() = E.translation();
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

}  // namespace

TEST(VisualMotionEstimator, RecoversPoseRejectsOutliers) {
  const Pose3 truth = vs::poseYaw(0.05, Vec3(0.1, -0.03, 0.2));
  const Problem p = makeProblem(truth, 0.5, 0.2, 1);
  const v::MotionEstimator est;
  ASSERT_TRUE(est.options().validate().empty());
  const v::MotionEstimate m = est.estimate(p.pts, p.px, vs::testIntrinsics());
  ASSERT_TRUE(m.solved) << m.reason;
  EXPECT_TRUE(m.well_conditioned) << m.reason;
  const Vec6 e = errorVector(truth, m.T_ref_cur);
  EXPECT_LT(e.head<3>().norm(), 0.01);
  EXPECT_LT(e.tail<3>().norm(), 0.002);
  int wrong = 0;
  for (std::size_t i = 0; i < p.pts.size(); ++i) wrong += (m.inliers[i] == p.outlier[i]) ? 1 : 0;
  EXPECT_LE(wrong, 5);  // a few noisy inliers may exceed 2 px
  int n_out = 0;
  for (bool o : p.outlier) n_out += o ? 1 : 0;
  EXPECT_NEAR(m.inlier_ratio, 1.0 - static_cast<double>(n_out) / p.pts.size(), 0.03);
  EXPECT_NEAR(m.sigma_px, 0.5, 0.1);
  EXPECT_NEAR(m.residual_rms_px, 0.5 * std::sqrt(2.0), 0.15);  // 2D error of 0.5 px per axis
  EXPECT_LT(m.condition, est.options().max_condition);
}

TEST(VisualMotionEstimator, CovarianceMatchesTheSpreadOfEstimates) {
  const Pose3 truth = vs::poseYaw(-0.03, Vec3(-0.05, 0.02, 0.15));
  const v::MotionEstimator est;
  const int trials = 60;
  Mat6 sample = Mat6::Zero();
  Mat6 predicted = Mat6::Zero();
  for (int k = 0; k < trials; ++k) {
    const Problem p = makeProblem(truth, 0.7, 0.0, 100 + k);
    const v::MotionEstimate m = est.estimate(p.pts, p.px, vs::testIntrinsics());
    ASSERT_TRUE(m.well_conditioned) << m.reason;
    const Vec6 e = errorVector(truth, m.T_ref_cur);
    sample += e * e.transpose() / trials;
    predicted += m.covariance / trials;
  }
  // Each standard deviation predicted within a factor 1.6 of the Monte-Carlo spread.
  for (int i = 0; i < 6; ++i) {
    const double ratio = std::sqrt(sample(i, i) / predicted(i, i));
    std::printf("axis %d: Monte-Carlo sigma / predicted sigma = %.2f\n", i, ratio);
    EXPECT_GT(ratio, 1.0 / 1.6) << "axis " << i;
    EXPECT_LT(ratio, 1.6) << "axis " << i;
  }
}

TEST(VisualMotionEstimator, IllConditionedAndDegenerateInputs) {
  const Pose3 truth = vs::poseYaw(0.02, Vec3(0.05, 0, 0.1));
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  const v::MotionEstimator est;
  // All features in one corner: solved, but not well conditioned (coverage).
  const Problem corner = makeProblem(truth, 0.3, 0.0, 5, 120, 100);
  const v::MotionEstimate mc = est.estimate(corner.pts, corner.px, K);
  EXPECT_FALSE(mc.well_conditioned);
  EXPECT_NE(mc.reason.find("cover"), std::string::npos) << mc.reason;
  // Too few correspondences.
  const Problem p = makeProblem(truth, 0.3, 0.0, 6);
  const std::vector<Vec3> few(p.pts.begin(), p.pts.begin() + 8);
  const std::vector<cv::Point2f> fewpx(p.px.begin(), p.px.begin() + 8);
  const v::MotionEstimate mf = est.estimate(few, fewpx, K);
  EXPECT_FALSE(mf.solved);
  EXPECT_NE(mf.reason.find("too few"), std::string::npos);
  // NaN / behind-camera points are ignored; size mismatch is reported.
  std::vector<Vec3> pts = p.pts;
  pts[0] = Vec3(std::nan(""), 0, 1);
  pts[1] = Vec3(0, 0, -2);
  const v::MotionEstimate mn = est.estimate(pts, p.px, K);
  EXPECT_TRUE(mn.well_conditioned) << mn.reason;
  EXPECT_FALSE(mn.inliers[0]);
  EXPECT_FALSE(mn.inliers[1]);
  EXPECT_FALSE(est.estimate(p.pts, fewpx, K).solved);
  // Pure garbage pixels: no consistent pose or not well conditioned.
  std::vector<cv::Point2f> junk = p.px;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 640), vv(0, 480);
  for (auto& q : junk) q = cv::Point2f(u(rng), vv(rng));
  EXPECT_FALSE(est.estimate(p.pts, junk, K).well_conditioned);
}

TEST(VisualMotionEstimator, CovarianceTransformByHand) {
  Mat6 cov = Mat6::Zero();
  cov(5, 5) = 1e-4;  // yaw about the camera z axis only
  Pose3 T = Pose3::Identity();
  T.translation() = Vec3(1.0, 0, 0);
  // A rotation about z at the camera shifts a body origin 1 m away along y: rho_b = t x phi.
  const Mat6 cb = v::transformCovariance(cov, T);
  EXPECT_NEAR(cb(5, 5), 1e-4, 1e-15);
  EXPECT_NEAR(cb(1, 1), 1e-4, 1e-15);
  EXPECT_NEAR(cb(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(cb(1, 5), -1e-4, 1e-15);
  v::MotionEstimatorOptions bad;
  bad.ransac_confidence = 1.0;
  EXPECT_FALSE(bad.validate().empty());
}

TEST(VisualMotionEstimator, PointCovarianceIsPropagatedIntoThePoseCovariance) {
  // Stereo-like landmarks (f B = 48 px m, disparity sigma 0.3 px) seen after a 0.3 m move:
  // with the landmark covariances the predicted spread matches the Monte-Carlo spread; with
  // pixel noise only it is clearly too small.
  const Pose3 truth = vs::poseYaw(0.05, Vec3(0.2, 0.0, 0.2));
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  const double fB = 48.0, sd = 0.3;
  const v::MotionEstimator est;
  const int trials = 60;
  Mat6 sample = Mat6::Zero(), with_cov = Mat6::Zero(), without = Mat6::Zero();
  for (int k = 0; k < trials; ++k) {
    Problem p = makeProblem(truth, 0.3, 0.0, 500 + k);
    std::mt19937 rng(900 + k);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<dynamic_fusion_slam::core::Mat3> covs;
    for (Vec3& X : p.pts) {
      const double d = fB / X.z();
      const Vec3 dp = X * (sd / d);
      covs.push_back(dp * dp.transpose());
      X += dp * n(rng);  // depth error along the ray
    }
    const v::MotionEstimate m = est.estimate(p.pts, p.px, K, Pose3::Identity(), &covs);
    const v::MotionEstimate m0 = est.estimate(p.pts, p.px, K);
    ASSERT_TRUE(m.solved) << m.reason;
    const Vec6 e = errorVector(truth, m.T_ref_cur);
    sample += e * e.transpose() / trials;
    with_cov += m.covariance / trials;
    without += m0.covariance / trials;
  }
  double worst_without = 0.0;
  for (int i = 0; i < 6; ++i) {
    const double ratio = std::sqrt(sample(i, i) / with_cov(i, i));
    std::printf("axis %d: MC / predicted with point covariance %.2f, pixel-only %.2f\n", i, ratio,
                std::sqrt(sample(i, i) / without(i, i)));
    EXPECT_GT(ratio, 1.0 / 1.5) << "axis " << i;
    EXPECT_LT(ratio, 1.5) << "axis " << i;
    worst_without = std::max(worst_without, std::sqrt(sample(i, i) / without(i, i)));
  }
  // Pixel-only (widened by the residuals) is still over-confident here.
  EXPECT_GT(worst_without, 1.25);
}

// A third of the observations are pushed 1.2 px along a direction each (as KLT tracks on a
// crease drift along the crease): given that direction as weak, the estimate mostly ignores
// the push; the other observations still fix the pose.
TEST(VisualMotionEstimator, WeakDirectionsDownWeightTheBiasedComponent) {
  const Pose3 truth = vs::poseYaw(0.02, Vec3(0.02, -0.01, 0.25));
  Problem p = makeProblem(truth, 0.2, 0.0, 7);
  std::vector<Eigen::Vector2d> weak(p.px.size(), Eigen::Vector2d::Zero());
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  for (std::size_t i = 0; i < p.px.size(); i += 3) {
    // Outward from the principal point (the epipolar direction of a forward motion).
    Eigen::Vector2d d(p.px[i].x - K.cx, p.px[i].y - K.cy);
    if (d.norm() < 20.0) continue;
    d.normalize();
    p.px[i] += cv::Point2f(static_cast<float>(1.2 * d.x()), static_cast<float>(1.2 * d.y()));
    weak[i] = d;
  }
  const v::MotionEstimator est;
  const v::MotionEstimate plain = est.estimate(p.pts, p.px, K);
  const v::MotionEstimate weighted = est.estimate(p.pts, p.px, K, Pose3::Identity(), nullptr, &weak);
  ASSERT_TRUE(plain.well_conditioned) << plain.reason;
  ASSERT_TRUE(weighted.well_conditioned) << weighted.reason;
  const double e_plain = errorVector(truth, plain.T_ref_cur).head<3>().norm();
  const double e_weighted = errorVector(truth, weighted.T_ref_cur).head<3>().norm();
  std::printf("translation error: plain %.4f m, weak directions %.4f m\n", e_plain, e_weighted);
  EXPECT_LT(e_weighted, 0.35 * e_plain);
  // Unit weight is the plain estimate.
  v::MotionEstimatorOptions o;
  o.weak_direction_weight = 1.0;
  const v::MotionEstimate same = v::MotionEstimator(o).estimate(p.pts, p.px, K, Pose3::Identity(), nullptr, &weak);
  EXPECT_LT((same.T_ref_cur.translation() - plain.T_ref_cur.translation()).norm(), 1e-6);
  o.weak_direction_weight = 0.0;
  EXPECT_FALSE(o.validate().empty());
}

// Weak directions are a noise model: they widen the covariance along them, but the reported
// degeneracy (the fusion widens the degenerate direction once more) stays the landmarks'
// geometry.
TEST(VisualMotionEstimator, WeakDirectionsWidenTheCovarianceNotTheDegeneracy) {
  const Pose3 truth = vs::poseYaw(0.02, Vec3(0.02, -0.01, 0.25));
  const Problem p = makeProblem(truth, 0.2, 0.0, 7);
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  std::vector<Eigen::Vector2d> weak(p.px.size(), Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < p.px.size(); ++i) {
    const Eigen::Vector2d d(p.px[i].x - K.cx, p.px[i].y - K.cy);
    if (d.norm() > 20.0) weak[i] = d.normalized();  // every one radial: forward is weak
  }
  const v::MotionEstimator est;
  const v::MotionEstimate plain = est.estimate(p.pts, p.px, K);
  const v::MotionEstimate weighted = est.estimate(p.pts, p.px, K, Pose3::Identity(), nullptr, &weak);
  ASSERT_TRUE(plain.well_conditioned) << plain.reason;
  ASSERT_TRUE(weighted.well_conditioned) << weighted.reason;
  std::printf("forward sigma plain %.4f weak %.4f m, degeneracy plain %.3f weak %.3f\n",
              std::sqrt(plain.covariance(2, 2)), std::sqrt(weighted.covariance(2, 2)), plain.degeneracy,
              weighted.degeneracy);
  EXPECT_GT(weighted.covariance(2, 2), 2.0 * plain.covariance(2, 2));
  EXPECT_NEAR(weighted.degeneracy, plain.degeneracy, 0.05);
  EXPECT_GT(std::abs(weighted.degenerate_direction.dot(plain.degenerate_direction)), 0.95);
}
