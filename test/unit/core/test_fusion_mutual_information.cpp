// Eq. 6: Gaussian mutual information of the innovations, penalty below tau.
#include "dynamic_fusion_slam/core/fusion/mutual_information.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace dynamic_fusion_slam::core;

namespace {
InnovationSample sample(double nu, double share) {
  InnovationSample s;
  s.innovation = Eigen::VectorXd::Constant(1, nu);
  s.prediction_share = Eigen::VectorXd::Constant(1, share);
  return s;
}
}  // namespace

TEST(FusionMutualInformation, HandComputedCorrelation) {
  // a - mean = (-2,-1,0,1,2), b - mean = (-2,0,-1,2,1): cov 8, vars 10, 10 -> rho 0.8.
  const std::vector<double> a = {1, 2, 3, 4, 5};
  const std::vector<double> b = {1, 3, 2, 5, 4};
  EXPECT_NEAR(correlation(a, b), 0.8, 1e-12);
  EXPECT_NEAR(gaussianMutualInformation(a, b), -0.5 * std::log(1.0 - 0.64), 1e-12);  // 0.5108
  const std::vector<double> neg = {5, 3, 4, 1, 2};  // -b + 6: rho -0.8, same information
  EXPECT_NEAR(gaussianMutualInformation(a, neg), 0.5108256237659907, 1e-12);
  // Constant stream, too few pairs, NaN entries skipped, identical streams bounded.
  EXPECT_TRUE(std::isnan(correlation(a, {2, 2, 2, 2, 2})));
  EXPECT_DOUBLE_EQ(gaussianMutualInformation(a, {2, 2, 2, 2, 2}), 0.0);
  EXPECT_DOUBLE_EQ(gaussianMutualInformation({1, 2}, {1, 3}), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NEAR(correlation({1, 2, 3, 4, 5, nan}, {1, 3, 2, 5, 4, 7}), 0.8, 1e-12);
  const double self = gaussianMutualInformation(a, a);
  EXPECT_TRUE(std::isfinite(self));
  EXPECT_GT(self, 5.0);
}

TEST(FusionMutualInformation, CorrelatedStreamsGiveTheAnalyticValue) {
  // a = x + 0.5 n1, b = x + n2 (x, n ~ N(0,1)): rho^2 = 1 / (1.25 * 2) = 0.4, I = -0.5 ln 0.6.
  // The prediction shares var(x) / var(nu) are 0.8 and 0.5: the expected information from
  // them, sqrt(0.8 * 0.5)^2 = 0.4, is the same value.
  MutualInformationOptions o;
  o.window = 2000;
  MutualInformation mi(o);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const double x = n(rng);
    mi.addStep(std::map<std::string, InnovationSample>{{"a", sample(x + 0.5 * n(rng), 0.8)},
                                                       {"b", sample(x + n(rng), 0.5)}});
  }
  EXPECT_EQ(mi.pairedSamples("a", "b"), 2000);
  // Standard error of the estimate ~ rho (1 - rho^2) / sqrt(n) / (1 - rho^2) ~ 0.014.
  EXPECT_NEAR(mi.pairInformation("a", "b"), -0.5 * std::log(0.6), 0.04);
  EXPECT_DOUBLE_EQ(mi.pairInformation("a", "b"), mi.pairInformation("b", "a"));
  EXPECT_DOUBLE_EQ(mi.pairInformation("a", "a"), 0.0);
  EXPECT_NEAR(mi.expectedPairInformation("a", "b"), -0.5 * std::log(0.6), 1e-9);
  EXPECT_NEAR(mi.sensor("a").expected, -0.5 * std::log(0.6), 1e-9);
  EXPECT_DOUBLE_EQ(mi.sensor("a").penalty, 0.0);
}

TEST(FusionMutualInformation, NoiseSensorDropsBelowTau) {
  MutualInformation mi;  // defaults: tau 0.05, window 30, penalty 2
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  int evaluations = 0, noise_penalised = 0, good_penalised = 0;
  for (int k = 0; k < 300; ++k) {
    // The IMU prediction error x is common to the two sensors that observe the motion.
    const Eigen::Vector3d x(n(rng), n(rng), n(rng));
    const Eigen::Vector3d lidar = x + 0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d stereo = x + 0.5 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d noise(n(rng), n(rng), n(rng));
    mi.addStep({{"lidar", lidar}, {"stereo", stereo}, {"noise", noise}});
    if (k < 30) continue;
    ++evaluations;
    const auto all = mi.evaluate();
    if (all.at("noise").penalty > 0.0) ++noise_penalised;
    if (all.at("lidar").penalty > 0.0 || all.at("stereo").penalty > 0.0) ++good_penalised;
  }
  const SensorInformation noise = mi.sensor("noise");
  const SensorInformation lidar = mi.sensor("lidar");
  EXPECT_EQ(noise.pairs, 2);
  EXPECT_LT(noise.information, 0.05);
  EXPECT_DOUBLE_EQ(noise.penalty, 2.0);
  // rho^2 = 1 / (1.09 * 1.25): I_lidar,stereo = 0.66, so I_lidar ~ (0.66 + ~0.02) / 2
  EXPECT_GT(lidar.information, 0.2);
  EXPECT_DOUBLE_EQ(lidar.penalty, 0.0);
  EXPECT_EQ(good_penalised, 0);
  EXPECT_GE(noise_penalised, evaluations * 9 / 10);
}

TEST(FusionMutualInformation, NeedsEnoughPairsAndHandlesBadInput) {
  MutualInformation mi;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 4; ++k) {
    mi.addStep({{"a", Eigen::Vector2d(k, 1.0 + k * k)}, {"b", Eigen::Vector2d(-k, 0.5 * k)}});
  }
  EXPECT_DOUBLE_EQ(mi.pairInformation("a", "b"), 0.0);  // 4 < min_pairs
  EXPECT_EQ(mi.sensor("a").pairs, 0);
  EXPECT_DOUBLE_EQ(mi.sensor("a").penalty, 0.0);  // unknown: no penalty
  mi.addStep({{"a", Eigen::Vector2d(nan, 0)}, {"b", Eigen::Vector3d(1, 2, 3)}});  // both ignored
  EXPECT_EQ(mi.pairedSamples("a", "b"), 4);
  mi.addStep({{"a", Eigen::Vector2d(4, 17)}, {"b", Eigen::Vector2d(-4, 2)}});
  EXPECT_EQ(mi.pairedSamples("a", "b"), 5);
  EXPECT_GT(mi.pairInformation("a", "b"), 1.0);  // perfectly (anti)correlated components
  EXPECT_DOUBLE_EQ(mi.sensor("only").penalty, 0.0);
  mi.addStep(std::map<std::string, Eigen::VectorXd>());
  mi.reset();
  EXPECT_TRUE(mi.evaluate().empty());
}

TEST(FusionMutualInformation, DisabledGivesNoPenalty) {
  MutualInformationOptions o = MutualInformationOptions::from(AdaptiveFusionOptions().staticFusion());
  EXPECT_FALSE(o.enabled);
  EXPECT_EQ(o.validate(), "");
  MutualInformation mi(o);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 30; ++k) {
    mi.addStep({{"a", Eigen::VectorXd::Constant(1, n(rng))}, {"b", Eigen::VectorXd::Constant(1, n(rng))}});
  }
  EXPECT_DOUBLE_EQ(mi.sensor("a").penalty, 0.0);
}

TEST(FusionMutualInformation, PredictionShareIsTheDiagonalRatio) {
  Eigen::Matrix2d P, R;
  P << 1.0, 0.3, 0.3, 4.0;
  R << 3.0, 0.0, 0.0, 4.0;
  const Eigen::VectorXd f = predictionShare(P, P + R);
  ASSERT_EQ(f.size(), 2);
  EXPECT_DOUBLE_EQ(f[0], 0.25);
  EXPECT_DOUBLE_EQ(f[1], 0.5);
  EXPECT_EQ(predictionShare(P, Eigen::Matrix3d::Identity()).size(), 0);  // sizes differ
  EXPECT_EQ(predictionShare(P, Eigen::Matrix2d::Zero()).size(), 0);      // no variance
  Eigen::Matrix2d Pneg = P;
  Pneg(0, 0) = -1.0;  // numerically negative: clamped
  EXPECT_DOUBLE_EQ(predictionShare(Pneg, P + R)[0], 0.0);
}

TEST(FusionMutualInformation, WithoutSharesTheExpectationIsUnknown) {
  MutualInformation plain;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 10; ++k) {
    plain.addStep({{"a", Eigen::VectorXd::Constant(1, n(rng))}, {"b", Eigen::VectorXd::Constant(1, n(rng))}});
  }
  EXPECT_TRUE(std::isnan(plain.expectedPairInformation("a", "b")));
  EXPECT_TRUE(std::isnan(plain.lowerPairInformation("a", "b")));
  EXPECT_TRUE(std::isnan(plain.sensor("a").expected));
  // A share vector of the wrong size or outside [0, 1] counts as not known.
  InnovationSample bad = sample(1.0, 0.5);
  bad.prediction_share = Eigen::Vector2d(0.5, 0.5);
  InnovationSample above = sample(1.0, 1.5);
  for (int k = 0; k < 30; ++k) {
    plain.addStep(std::map<std::string, InnovationSample>{{"a", bad}, {"b", above}});
  }
  EXPECT_TRUE(std::isnan(plain.expectedPairInformation("a", "b")));
}

TEST(FusionMutualInformation, ANoiseDominatedHealthySensorIsNotPenalised) {
  // Three sensors over a common prediction error x (var 1). "lidar" and "wheels" are precise
  // (noise sd 0.3: share 0.92); "camera" is healthy but its stated noise (sd 5) dominates
  // (share 0.04): its innovations carry ~0.02 nats, below tau, as health predicts.
  // "stuck" states the lidar's covariance but outputs its own noise: it is penalised.
  MutualInformation mi;  // tau 0.05, window 30, significance_z 2
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const double precise = 1.0 / (1.0 + 0.09), vague = 1.0 / (1.0 + 25.0);
  int evaluations = 0, camera_penalised = 0, stuck_penalised = 0, camera_below_tau = 0;
  for (int k = 0; k < 300; ++k) {
    const double x = n(rng);
    mi.addStep(std::map<std::string, InnovationSample>{
        {"lidar", sample(x + 0.3 * n(rng), precise)},
        {"wheels", sample(x + 0.3 * n(rng), precise)},
        {"camera", sample(x + 5.0 * n(rng), vague)},
        {"stuck", sample(n(rng), precise)}});
    if (k < 30) continue;
    ++evaluations;
    const SensorInformation cam = mi.sensor("camera");
    EXPECT_DOUBLE_EQ(cam.lower, 0.0);  // nothing a 30-step estimate could show
    camera_below_tau += cam.information < mi.options().tau ? 1 : 0;
    camera_penalised += cam.penalty > 0.0 ? 1 : 0;
    stuck_penalised += mi.sensor("stuck").penalty > 0.0 ? 1 : 0;
    EXPECT_DOUBLE_EQ(mi.sensor("lidar").penalty, 0.0);
  }
  EXPECT_GT(camera_below_tau, evaluations / 2);  // the old rule would penalise it
  EXPECT_LT(camera_penalised, evaluations / 20);
  EXPECT_GT(stuck_penalised, evaluations * 8 / 10);
  // The lower bound by hand for the stuck sensor against lidar (30 pairs): rho = 0.917,
  // atanh 1.57 - 2 / sqrt(27) = 1.19 -> rho 0.83, L = -0.5 ln(1 - 0.83^2) = 0.58.
  const double rho = std::sqrt(precise * precise);
  const double lo = std::tanh(std::atanh(rho) - 2.0 / std::sqrt(27.0));
  EXPECT_NEAR(mi.lowerPairInformation("stuck", "lidar"), -0.5 * std::log(1.0 - lo * lo), 1e-9);
  MutualInformationOptions o;
  o.significance_z = -1.0;
  EXPECT_NE(o.validate(), "");
}
