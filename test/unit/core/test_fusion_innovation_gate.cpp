// Eq. 3: ||nu|| > gamma sqrt(tr Sigma) with gamma adapted to the recent spread.
#include "dynamic_fusion_slam/core/fusion/innovation_gate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace dynamic_fusion_slam::core;

namespace {
// A 2-D innovation with ratio r against Sigma = I (tr = 2).
Eigen::VectorXd withRatio(double r) { return Eigen::Vector2d(r * std::sqrt(2.0), 0.0); }
const Eigen::MatrixXd kI2 = Eigen::Matrix2d::Identity();
}  // namespace

TEST(FusionInnovationGate, FixedGateHandComputed) {
  // ||(3, 4)|| = 5, tr diag(4, 5) = 9: r = 5 / 3.
  const Eigen::Vector2d nu(3.0, 4.0);
  const Eigen::Matrix2d sigma = Eigen::Vector2d(4.0, 5.0).asDiagonal();
  GateResult g = gateInnovation(nu, sigma, 2.0);
  EXPECT_TRUE(g.valid);
  EXPECT_TRUE(g.accept);
  EXPECT_NEAR(g.ratio, 5.0 / 3.0, 1e-12);
  g = gateInnovation(nu, sigma, 1.5);
  EXPECT_FALSE(g.accept);
  EXPECT_DOUBLE_EQ(g.gamma, 1.5);
}

TEST(FusionInnovationGate, BadInputRejected) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(gateInnovation(Eigen::Vector2d(nan, 0), kI2, 3.0).valid);
  EXPECT_FALSE(gateInnovation(Eigen::Vector3d(1, 0, 0), kI2, 3.0).valid);  // size mismatch
  EXPECT_FALSE(gateInnovation(Eigen::Vector2d(1, 0), Eigen::Matrix2d::Zero(), 3.0).valid);
  EXPECT_FALSE(gateInnovation(Eigen::VectorXd(), Eigen::MatrixXd(), 3.0).valid);
  const GateResult g = gateInnovation(Eigen::Vector2d(1, 0), -kI2, 3.0);
  EXPECT_FALSE(g.valid);
  EXPECT_FALSE(g.accept);
  InnovationGate gate;
  EXPECT_FALSE(gate.test(Eigen::Vector2d(nan, 0), kI2).accept);
  EXPECT_DOUBLE_EQ(gate.spread(), 1.0);  // bad input leaves no trace
}

TEST(FusionInnovationGate, MahalanobisHandComputed) {
  const Eigen::Matrix2d diag = Eigen::Vector2d(4.0, 5.0).asDiagonal();
  EXPECT_NEAR(mahalanobisSquared(Eigen::Vector2d(3, 4), diag), 9.0 / 4.0 + 16.0 / 5.0, 1e-12);
  Eigen::Matrix2d s;
  s << 2, 1, 1, 2;  // inverse = [[2, -1], [-1, 2]] / 3
  EXPECT_NEAR(mahalanobisSquared(Eigen::Vector2d(1, 1), s), 2.0 / 3.0, 1e-12);
  Eigen::Matrix2d indefinite;
  indefinite << 1, 2, 2, 1;
  EXPECT_TRUE(std::isnan(mahalanobisSquared(Eigen::Vector2d(1, 1), indefinite)));
  EXPECT_TRUE(std::isnan(mahalanobisSquared(Eigen::Vector3d(1, 1, 1), s)));
}

TEST(FusionInnovationGate, GammaAdaptsToTheRecentSpread) {
  GateOptions o;  // gamma 3 in [2, 6]
  o.window = 4;
  InnovationGate gate(o);
  EXPECT_DOUBLE_EQ(gate.currentGamma(), 3.0);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(gate.test(withRatio(2.0), kI2).accept);
  EXPECT_NEAR(gate.spread(), 2.0, 1e-12);
  EXPECT_NEAR(gate.currentGamma(), 6.0, 1e-12);  // 3 * 2, at gamma_max
  const GateResult g = gate.test(withRatio(1.0), kI2);
  EXPECT_NEAR(g.gamma, 6.0, 1e-12);
  // window {2, 2, 2, 1}: s = sqrt(13 / 4)
  EXPECT_NEAR(gate.currentGamma(), 3.0 * std::sqrt(13.0 / 4.0), 1e-12);
  for (int k = 0; k < 4; ++k) gate.test(withRatio(0.5), kI2);
  EXPECT_NEAR(gate.spread(), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(gate.currentGamma(), 2.0);  // 1.5 clamped to gamma_min
  // A rejected ratio does not widen the gate.
  EXPECT_FALSE(gate.test(withRatio(2.5), kI2).accept);
  EXPECT_DOUBLE_EQ(gate.currentGamma(), 2.0);
  gate.reset();
  EXPECT_DOUBLE_EQ(gate.currentGamma(), 3.0);
}

TEST(FusionInnovationGate, FixedAndDisabled) {
  GateOptions fixed;
  fixed.adapt = false;
  InnovationGate g(fixed);
  for (int k = 0; k < 10; ++k) g.test(withRatio(2.9), kI2);
  EXPECT_DOUBLE_EQ(g.currentGamma(), 3.0);
  EXPECT_FALSE(g.test(withRatio(3.1), kI2).accept);

  GateOptions off;
  off.enabled = false;
  InnovationGate open(off);
  const GateResult r = open.test(withRatio(100.0), kI2);
  EXPECT_TRUE(r.accept);
  EXPECT_NEAR(r.ratio, 100.0, 1e-9);
  EXPECT_FALSE(GateOptions::from(AdaptiveFusionOptions().staticFusion()).enabled);
}

TEST(FusionInnovationGate, OptionsFromFusionCfg) {
  AdaptiveFusionOptions a;
  const GateOptions g = GateOptions::from(a);
  EXPECT_DOUBLE_EQ(g.gamma, 3.0);
  EXPECT_EQ(g.window, a.complexity_window);
  EXPECT_EQ(g.validate(), "");
  GateOptions bad = g;
  bad.gamma_max = 1.0;
  EXPECT_NE(bad.validate(), "");
}
