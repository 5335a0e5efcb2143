// Eq. 4: rho(xi) = xi^2 / (1 + lambda |xi|) as a ceres::LossFunction of s = xi^2.
#include "dynamic_fusion_slam/core/fusion/robust_loss.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

using namespace dynamic_fusion_slam::core;

TEST(FusionRobustLoss, HandComputedValues) {
  // lambda 0.5, s = 4 (xi = 2): rho = 4/2 = 2; rho' = 1.5/4; rho'' = -0.5*4/(4*2*8) = -1/32.
  AdaptiveRobustLoss loss(0.5);
  double rho[3];
  loss.Evaluate(4.0, rho);
  EXPECT_NEAR(rho[0], 2.0, 1e-15);
  EXPECT_NEAR(rho[1], 0.375, 1e-15);
  EXPECT_NEAR(rho[2], -1.0 / 32.0, 1e-15);
  EXPECT_NEAR(robustRhoOfNorm(2.0, 0.5), 2.0, 1e-15);
  EXPECT_NEAR(robustRhoOfNorm(-2.0, 0.5), 2.0, 1e-15);  // |xi|
  EXPECT_DOUBLE_EQ(loss.lambda(), 0.5);
  loss.setLambda(2.0);
  loss.Evaluate(4.0, rho);
  EXPECT_NEAR(rho[0], 4.0 / 5.0, 1e-15);
}

TEST(FusionRobustLoss, DerivativesMatchFiniteDifferences) {
  for (double lambda : {0.05, 0.5, 2.0, 10.0}) {
    for (double s : {1e-6, 1e-4, 1e-2, 0.1, 1.0, 3.0, 10.0, 100.0, 1e4, 1e6}) {
      SCOPED_TRACE(testing::Message() << "lambda " << lambda << " s " << s);
      const double h = 1e-4 * s;
      double c[3], p[3], m[3];
      evaluateRobustLoss(s, lambda, c);
      evaluateRobustLoss(s + h, lambda, p);
      evaluateRobustLoss(s - h, lambda, m);
      const double d1 = (p[0] - m[0]) / (2.0 * h);
      const double d2 = (p[1] - m[1]) / (2.0 * h);
      EXPECT_NEAR(c[1], d1, 1e-6 * std::abs(c[1]) + 1e-12);
      EXPECT_NEAR(c[2], d2, 1e-5 * std::abs(c[2]) + 1e-12);
      // rho(s) agrees with rho(xi) of the paper for xi = sqrt(s).
      EXPECT_NEAR(c[0], robustRhoOfNorm(std::sqrt(s), lambda), 1e-12 * (1.0 + c[0]));
      EXPECT_GT(c[1], 0.0);
      EXPECT_LE(c[1], 1.0);
      EXPECT_LT(c[2], 0.0);
    }
  }
}

TEST(FusionRobustLoss, NearZeroAndLambdaZero) {
  double rho[3];
  evaluateRobustLoss(0.0, 0.5, rho);
  EXPECT_DOUBLE_EQ(rho[0], 0.0);
  EXPECT_DOUBLE_EQ(rho[1], 1.0);  // Ceres' convention rho'(0) = 1
  EXPECT_TRUE(std::isfinite(rho[2]));
  EXPECT_LT(rho[2], 0.0);
  evaluateRobustLoss(1e-20, 0.5, rho);  // rho' -> 1 as s -> 0
  EXPECT_NEAR(rho[1], 1.0, 1e-9);
  EXPECT_TRUE(std::isfinite(rho[2]));
  for (double s : {0.0, 1e-8, 0.3, 7.0, 1e8}) {
    evaluateRobustLoss(s, 0.0, rho);  // plain quadratic
    EXPECT_DOUBLE_EQ(rho[0], s);
    EXPECT_DOUBLE_EQ(rho[1], 1.0);
    EXPECT_DOUBLE_EQ(rho[2], 0.0);
  }
  // Large residuals: L1 tail, rho ~ xi / lambda.
  evaluateRobustLoss(1e12, 0.5, rho);
  EXPECT_NEAR(rho[0] / (1e6 / 0.5), 1.0, 1e-5);
}

TEST(FusionRobustLoss, BadInput) {
  double rho[3];
  evaluateRobustLoss(std::numeric_limits<double>::quiet_NaN(), 0.5, rho);
  EXPECT_DOUBLE_EQ(rho[0], 0.0);
  evaluateRobustLoss(-1.0, 0.5, rho);
  EXPECT_DOUBLE_EQ(rho[0], 0.0);
  evaluateRobustLoss(4.0, std::numeric_limits<double>::quiet_NaN(), rho);  // lambda -> 0
  EXPECT_DOUBLE_EQ(rho[0], 4.0);
  evaluateRobustLoss(std::numeric_limits<double>::infinity(), 0.5, rho);
  EXPECT_TRUE(std::isinf(rho[0]));
  EXPECT_DOUBLE_EQ(rho[1], 0.0);
}

namespace {
struct Offset {
  explicit Offset(double d) : d_(d) {}
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = (x[0] - T(d_)) / T(0.1);  // whitened: sigma 0.1
    return true;
  }
  double d_;
};

double robustMean(const std::vector<double>& data, ceres::LossFunction* (*make)()) {
  double x = 0.0;
  ceres::Problem problem;
  for (double d : data) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Offset, 1, 1>(new Offset(d)), make(), &x);
  }
  ceres::Solver::Options o;
  o.max_num_iterations = 100;
  o.function_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  return x;
}
}  // namespace

TEST(FusionRobustLoss, InCeresTheOutlierLosesItsPull) {
  const std::vector<double> data = {0.0, 0.1, -0.1, 0.05, -0.05, 10.0};
  const double plain = robustMean(data, []() -> ceres::LossFunction* { return nullptr; });
  EXPECT_NEAR(plain, 10.0 / 6.0, 1e-6);
  const double lambda0 =
      robustMean(data, []() -> ceres::LossFunction* { return new AdaptiveRobustLoss(0.0); });
  EXPECT_NEAR(lambda0, 10.0 / 6.0, 1e-6);  // lambda 0: the plain least-squares mean
  const double robust =
      robustMean(data, []() -> ceres::LossFunction* { return new AdaptiveRobustLoss(0.5); });
  EXPECT_LT(std::abs(robust), 0.25);
  // Stationarity of 1/2 sum rho(r^2): sum rho'(r_i^2) r_i = 0 at the solution.
  double g = 0.0;
  for (double d : data) {
    const double r = (robust - d) / 0.1;
    double rho[3];
    evaluateRobustLoss(r * r, 0.5, rho);
    g += rho[1] * r;
  }
  EXPECT_NEAR(g, 0.0, 1e-4);  // (the outlier alone contributes rho' r ~ -1)
}
