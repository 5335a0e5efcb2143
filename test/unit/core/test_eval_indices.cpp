// Tests of the project's indices ICI, ATI and FTS (core::eval) against hand-computed values.
#include "dynamic_fusion_slam/core/eval/indices.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::eval;

namespace {

StampedPose at(double t, const Vec3& p) {
  StampedPose sp;
  sp.t = t;
  sp.pose = Pose3::Identity();
  sp.pose.translation() = p;
  return sp;
}

StampedCovariance cov(double t, const Mat3& c) {
  StampedCovariance s;
  s.t = t;
  s.covariance = c;
  return s;
}

Alignment identity() {
  Alignment a;
  a.ok = true;
  return a;
}

}  // namespace

TEST(EvalIndices, ThresholdIsTheThreeSigmaChiSquareQuantile) {
  EXPECT_NEAR(kChi2ThreeDofThreeSigma, 14.16, 0.005);
}

TEST(EvalIndices, PositionNees) {
  const Mat3 C = Vec3(1.0, 4.0, 9.0).asDiagonal();
  EXPECT_NEAR(positionNees(Vec3(1, 2, 3), C), 3.0, 1e-12);
  Mat3 full;
  full << 2, 1, 0, 1, 2, 0, 0, 0, 1;  // inverse [[2,-1],[-1,2]]/3 on xy
  EXPECT_NEAR(positionNees(Vec3(1, 0, 0), full), 2.0 / 3.0, 1e-12);
  EXPECT_TRUE(std::isinf(positionNees(Vec3(1, 0, 0), Vec3(1.0, -1.0, 1.0).asDiagonal())));
  EXPECT_TRUE(std::isinf(positionNees(Vec3(1, 0, 0), Vec3(1.0, 0.0, 1.0).asDiagonal())));
  Mat3 nan = Mat3::Identity();
  nan(1, 1) = std::nan("");
  EXPECT_TRUE(std::isinf(positionNees(Vec3(1, 0, 0), nan)));
}

TEST(EvalIndices, IciCountsPosesInsideTheBound) {
  // sigma 0.1 m per axis; errors 0.1 (NEES 1), 0.3 (9), 0.38 (14.44), 1.0 (100) m along x,
  // a pose without covariance and one with a non-positive-definite covariance.
  Trajectory gt, est;
  const double err[6] = {0.1, 0.3, 0.38, 1.0, 0.0, 0.0};
  std::vector<double> stamps;
  for (int k = 0; k < 6; ++k) {
    gt.push_back(at(k, Vec3(k, 0, 0)));
    est.push_back(at(k, Vec3(k + err[k], 0, 0)));
    stamps.push_back(k);
  }
  const Mat3 C = 0.01 * Mat3::Identity();
  std::vector<StampedCovariance> covs{cov(0, C), cov(1, C), cov(2.00001, C), cov(3, C),
                                      cov(5, -C)};
  const IciResult r = computeIci(gt, est, stamps, covs, identity());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.evaluated, 5u);
  EXPECT_EQ(r.consistent, 2u);
  EXPECT_EQ(r.without_covariance, 1u);
  EXPECT_EQ(r.not_positive_definite, 1u);
  EXPECT_DOUBLE_EQ(r.ici, 0.4);
  EXPECT_NEAR(r.mean_nees, (1.0 + 9.0 + 14.44 + 100.0) / 4.0, 1e-9);
}

TEST(EvalIndices, IciMapsTheCovarianceThroughTheAlignment) {
  // Estimate frame: covariance diag(a, b, c). Alignment: scale 2, rotation 90 deg about z, so
  // the covariance in the ground-truth frame is 4 diag(b, a, c). An error of m along gt x has
  // NEES m^2 / (4 b).
  const double a = 0.01, b = 0.04, c = 0.09;
  Alignment al;
  al.ok = true;
  al.scale = 2.0;
  al.rotation = Eigen::AngleAxisd(1.5707963267948966, Vec3::UnitZ()).toRotationMatrix();
  al.translation = Vec3(1, 1, 1);
  const Vec3 p_est(0.5, -0.25, 2.0);
  const double m = 1.2;
  Trajectory gt{at(0.0, al.apply(p_est) + Vec3(m, 0, 0))};
  Trajectory est{at(0.0, p_est)};
  const Mat3 C = Vec3(a, b, c).asDiagonal();
  const IciResult r = computeIci(gt, est, {0.0}, {cov(0.0, C)}, al);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.mean_nees, m * m / (4.0 * b), 1e-9);  // 9.0: consistent
  EXPECT_DOUBLE_EQ(r.ici, 1.0);
}

TEST(EvalIndices, IciBadInput) {
  Trajectory one{at(0.0, Vec3::Zero())};
  const std::vector<StampedCovariance> covs{cov(10.0, Mat3::Identity())};
  const IciResult none = computeIci(one, one, {0.0}, covs, identity());
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.error.find("no matched pose has a covariance"), std::string::npos);
  EXPECT_FALSE(computeIci(one, one, {}, covs, identity()).ok);
  EXPECT_FALSE(computeIci(one, one, {0.0}, {}, identity()).ok);
  EXPECT_FALSE(computeIci(one, one, {0.0}, covs, Alignment()).ok);
}

TEST(EvalIndices, AtiHandValues) {
  // d_ref = 1 % of 10 m = 0.1 m
  EXPECT_NEAR(computeAti(0.9, 0.05, 10.0), 0.9 * std::exp(-0.5), 1e-15);
  EXPECT_DOUBLE_EQ(computeAti(1.0, 0.0, 3.0), 1.0);
  EXPECT_NEAR(computeAti(1.0, 0.1, 10.0), std::exp(-1.0), 1e-15);
  EXPECT_TRUE(std::isnan(computeAti(1.0, 0.1, 0.0)));
  EXPECT_TRUE(std::isnan(computeAti(std::nan(""), 0.1, 1.0)));
}

TEST(EvalIndices, FtsHandValues) {
  const std::vector<FaultOutcome> f{{1.0, 0}, {0.5, 20}, {1.0, -1}, {0.8, 60}};
  // 1 * 1 + 0.5 * (1 - 20/40) + 0 + 0.8 * (1 - 40/40) = 1.25, mean over 4
  EXPECT_DOUBLE_EQ(computeFts(f), 0.3125);
  EXPECT_DOUBLE_EQ(computeFts({{1.0, 0}}), 1.0);
  EXPECT_DOUBLE_EQ(computeFts({{1.0, 10}}, 20), 0.5);
  EXPECT_TRUE(std::isnan(computeFts({})));
  EXPECT_TRUE(std::isnan(computeFts(f, 0)));
}
