// Unscented transform: exact for linear maps, Monte-Carlo agreement for polar -> Cartesian,
// navigation-state propagation through the IMU dynamics against the linearised propagation.
#include "dynamic_fusion_slam/core/imu/unscented_transform.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace dynamic_fusion_slam::core;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

std::vector<ImuSample> turningSamples(double t0, double duration, double dt) {
  std::vector<ImuSample> s;
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k <= n; ++k) {
    const double t = t0 + k * dt;
    ImuSample x;
    x.t = t;
    x.gyro = Vec3(0.2 * std::sin(t), 0.1, 0.6);
    x.accel = Vec3(0.5 + 0.3 * std::cos(2 * t), 0.2, kGravity + 0.1 * std::sin(t));
    s.push_back(x);
  }
  return s;
}

NavState startState(double t) {
  NavState x;
  x.t = t;
  x.pose.linear() = expSO3(Vec3(0.05, -0.03, 0.4));
  x.pose.translation() = Vec3(1, 2, 0.5);
  x.velocity = Vec3(0.8, -0.2, 0.05);
  x.gyro_bias = Vec3(0.002, -0.001, 0.003);
  x.accel_bias = Vec3(0.02, 0.01, -0.03);
  return x;
}

Mat15 startCovariance() {
  Vec15 sd;
  sd << 0.02, 0.02, 0.02, 0.01, 0.01, 0.02, 0.05, 0.05, 0.05, 1e-3, 1e-3, 1e-3, 0.02, 0.02, 0.02;
  return sd.cwiseAbs2().asDiagonal();
}

}  // namespace

TEST(UnscentedTransform, LinearMapIsExact) {
  MatrixXd A(3, 4);
  A << 1, 2, 0, -1, 0.5, -1, 3, 0, 0, 0, 1, 2;
  VectorXd b(3);
  b << 0.1, -0.2, 0.3;
  VectorXd mu(4);
  mu << 1, -1, 0.5, 2;
  MatrixXd L(4, 4);
  L << 1, 0, 0, 0, 0.3, 0.5, 0, 0, -0.2, 0.1, 0.8, 0, 0.4, 0.0, -0.3, 0.2;
  const MatrixXd P = L * L.transpose();
  for (const double alpha : {1.0, 0.5, 1e-2}) {
    UnscentedOptions o;
    o.alpha = alpha;
    const UtResult r = unscentedPropagate(mu, P, [&](const VectorXd& x) -> VectorXd { return A * x + b; }, o);
    ASSERT_TRUE(r.ok) << r.why;
    EXPECT_NEAR((r.mean - (A * mu + b)).norm(), 0.0, 1e-9) << alpha;
    EXPECT_NEAR((r.cov - A * P * A.transpose()).norm(), 0.0, 1e-8 * (A * P * A.transpose()).norm()) << alpha;
    EXPECT_NEAR((r.cross - P * A.transpose()).norm(), 0.0, 1e-8) << alpha;
  }
}

TEST(UnscentedTransform, PolarToCartesianMatchesMonteCarlo) {
  VectorXd mu(2);
  mu << 1.0, 0.3;  // range [m], bearing [rad]
  MatrixXd P = MatrixXd::Zero(2, 2);
  P(0, 0) = 0.05 * 0.05;
  P(1, 1) = std::pow(15.0 * M_PI / 180.0, 2);
  const auto f = [](const VectorXd& x) -> VectorXd {
    VectorXd y(2);
    y << x(0) * std::cos(x(1)), x(0) * std::sin(x(1));
    return y;
  };
  // Julier & Uhlmann's choice for Gaussian inputs, kappa = 3 - L (matches the fourth moments).
  UnscentedOptions julier;
  julier.alpha = 1.0;
  julier.beta = 0.0;
  julier.kappa = 3.0 - 2.0;
  const UtResult r = unscentedPropagate(mu, P, f, julier);
  ASSERT_TRUE(r.ok) << r.why;
  const UtResult rd = unscentedPropagate(mu, P, f);  // defaults (alpha 1, beta 2, kappa 0)
  ASSERT_TRUE(rd.ok) << rd.why;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  const int N = 400000;
  VectorXd m = VectorXd::Zero(2);
  MatrixXd C = MatrixXd::Zero(2, 2);
  std::vector<VectorXd> ys;
  ys.reserve(N);
  for (int i = 0; i < N; ++i) {
    VectorXd x(2);
    x << mu(0) + 0.05 * n01(rng), mu(1) + std::sqrt(P(1, 1)) * n01(rng);
    ys.push_back(f(x));
    m += ys.back() / N;
  }
  for (const VectorXd& y : ys) C += (y - m) * (y - m).transpose() / (N - 1);
  std::printf("[UT polar] MC mean (%.5f, %.5f) cov [%.4e %.4e %.4e]\n", m(0), m(1), C(0, 0), C(0, 1), C(1, 1));
  std::printf("[UT polar] UT kappa=1 beta=0 mean (%.5f, %.5f) cov [%.4e %.4e %.4e]\n", r.mean(0),
              r.mean(1), r.cov(0, 0), r.cov(0, 1), r.cov(1, 1));
  std::printf("[UT polar] UT defaults      mean (%.5f, %.5f) cov [%.4e %.4e %.4e]\n", rd.mean(0),
              rd.mean(1), rd.cov(0, 0), rd.cov(0, 1), rd.cov(1, 1));
  EXPECT_NEAR((r.mean - m).norm() / m.norm(), 0.0, 0.005);
  EXPECT_NEAR((rd.mean - m).norm() / m.norm(), 0.0, 0.005);
  const double scale = std::sqrt(C(0, 0) * C(1, 1));
  EXPECT_NEAR(r.cov(0, 0) / C(0, 0), 1.0, 0.05);
  EXPECT_NEAR(r.cov(1, 1) / C(1, 1), 1.0, 0.05);
  EXPECT_NEAR((r.cov(0, 1) - C(0, 1)) / scale, 0.0, 0.05);
  // The defaults (beta = 2) err on the large side here: conservative for gating.
  EXPECT_GE(rd.cov(0, 0), C(0, 0));
  EXPECT_GE(rd.cov(1, 1), 0.97 * C(1, 1));
  // Linearisation (first order) misses the mean shift the UT captures: E[r cos(th)] < cos(mu).
  EXPECT_LT(r.mean(0), std::cos(mu(1)) - 0.02);
}

TEST(UnscentedTransform, SemidefiniteAndBadCovariances) {
  VectorXd mu = VectorXd::Zero(3);
  MatrixXd P = MatrixXd::Zero(3, 3);
  P(0, 0) = 1.0;
  P(1, 1) = 0.0;  // no uncertainty along y
  P(2, 2) = 4.0;
  const auto id = [](const VectorXd& x) -> VectorXd { return 2.0 * x; };
  UtResult r = unscentedPropagate(mu, P, id);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_TRUE(r.semidefinite);
  EXPECT_NEAR((r.cov - 4.0 * P).norm(), 0.0, 1e-12);
  // Zero covariance: the mean goes through f, zero covariance out.
  r = unscentedPropagate(mu, MatrixXd::Zero(3, 3), id);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_NEAR(r.cov.norm(), 0.0, 1e-15);
  // Indefinite, non-symmetric, non-finite, wrong size: refused.
  MatrixXd bad = P;
  bad(1, 1) = -0.5;
  EXPECT_FALSE(unscentedPropagate(mu, bad, id).ok);
  bad = P;
  bad(0, 2) = 0.5;
  EXPECT_FALSE(unscentedPropagate(mu, bad, id).ok);
  bad = P;
  bad(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(unscentedPropagate(mu, bad, id).ok);
  EXPECT_FALSE(unscentedPropagate(mu, MatrixXd::Identity(2, 2), id).ok);
  VectorXd nan_mu = mu;
  nan_mu(0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(unscentedPropagate(nan_mu, P, id).ok);
  // A function that returns NaN or changes size.
  EXPECT_FALSE(unscentedPropagate(mu, P, [](const VectorXd& x) -> VectorXd {
                 return x * std::numeric_limits<double>::quiet_NaN(); }).ok);
  EXPECT_FALSE(unscentedPropagate(mu, P, [](const VectorXd& x) -> VectorXd {
                 return x(0) > 0 ? VectorXd(VectorXd::Zero(2)) : VectorXd(VectorXd::Zero(3)); }).ok);
  UnscentedOptions o;
  o.alpha = 0.0;
  EXPECT_FALSE(o.validate().empty());
  EXPECT_FALSE(unscentedPropagate(mu, P, id, o).ok);
}

TEST(UnscentedTransform, RetractLocalRoundTrip) {
  const NavState x = startState(0.0);
  Vec15 d;
  d << 0.1, -0.2, 0.3, 0.01, 0.02, -0.03, 0.5, 0.4, 0.3, 1e-3, 2e-3, 3e-3, 0.01, 0.02, 0.03;
  EXPECT_NEAR((navStateLocal(x, navStateRetract(x, d)) - d).norm(), 0.0, 1e-12);
}

TEST(UnscentedTransform, ImuPropagationMatchesLinearisedForSmallIntervals) {
  const NavState x = startState(0.0);
  const Mat15 P = startCovariance();
  const std::vector<ImuSample> s = turningSamples(0.0, 0.05, 0.005);
  const PreintegrationOptions noise;
  const NavUtResult r = unscentedPropagateNavState(x, P, s, noise);
  ASSERT_TRUE(r.ok) << r.why;
  ImuPreintegration pre(noise, x.gyro_bias, x.accel_bias);
  ASSERT_TRUE(pre.integrateInterval(s, 0.0, 0.05));
  const Mat15 lin = pre.propagateCovariance(x, P);
  const NavState pred = pre.predict(x);
  EXPECT_NEAR((r.mean.pose.translation() - pred.pose.translation()).norm(), 0.0, 1e-5);
  EXPECT_NEAR(logSO3(r.mean.pose.linear().transpose() * pred.pose.linear()).norm(), 0.0, 1e-6);
  EXPECT_NEAR((r.mean.velocity - pred.velocity).norm(), 0.0, 1e-4);
  // Entry-wise, relative to the geometric mean of the diagonals (a correlation-like measure).
  double worst = 0.0;
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j)
      worst = std::max(worst, std::abs(r.cov(i, j) - lin(i, j)) / std::sqrt(lin(i, i) * lin(j, j)));
  std::printf("[UT imu] 0.05 s: worst normalised UT vs linearised covariance difference %.2e\n", worst);
  EXPECT_LT(worst, 0.01);
  for (int i = 0; i < 15; ++i) EXPECT_NEAR(r.cov(i, i) / lin(i, i), 1.0, 0.01) << i;
}

TEST(UnscentedTransform, ImuPropagationCovarianceGrowsWithTime) {
  const NavState x = startState(0.0);
  const Mat15 P = startCovariance();
  const std::vector<ImuSample> all = turningSamples(0.0, 2.0, 0.005);
  double last_pos = P.block<3, 3>(kErrP, kErrP).trace();
  // Body-frame attitude errors rotate among the axes as the body turns: their trace grows.
  double last_rot = P.block<3, 3>(kErrR, kErrR).trace();
  for (const double T : {0.1, 0.5, 1.0, 2.0}) {
    const std::vector<ImuSample> s = sliceImuSamples(all, 0.0, T);
    const NavUtResult r = unscentedPropagateNavState(x, P, s);
    ASSERT_TRUE(r.ok) << r.why;
    const double pos = r.cov.block<3, 3>(kErrP, kErrP).trace();
    const double rot = r.cov.block<3, 3>(kErrR, kErrR).trace();
    EXPECT_GT(pos, last_pos) << T;
    EXPECT_GT(rot, last_rot) << T;
    Eigen::SelfAdjointEigenSolver<Mat15> es(r.cov);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << T;
    EXPECT_TRUE((r.cov - r.cov_no_noise).diagonal().minCoeff() >= 0.0);
    last_pos = pos;
    last_rot = rot;
  }
}

TEST(UnscentedTransform, ImuPropagationRefusesBadInput) {
  const NavState x = startState(0.0);
  const Mat15 P = startCovariance();
  std::vector<ImuSample> s = turningSamples(0.0, 0.1, 0.005);
  EXPECT_FALSE(unscentedPropagateNavState(x, P, {}).ok);
  EXPECT_FALSE(unscentedPropagateNavState(x, P, {s[0]}).ok);
  EXPECT_FALSE(unscentedPropagateNavState(startState(0.3), P, s).ok);  // wrong start stamp
  std::vector<ImuSample> bad = s;
  bad[5].gyro.y() = std::numeric_limits<double>::quiet_NaN();
  NavUtResult r = unscentedPropagateNavState(x, P, bad);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.why.empty());
  bad = s;
  std::swap(bad[3], bad[4]);  // out of order
  EXPECT_FALSE(unscentedPropagateNavState(x, P, bad).ok);
  Mat15 badP = P;
  badP(0, 0) = -1.0;
  EXPECT_FALSE(unscentedPropagateNavState(x, badP, s).ok);
  NavState nan_state = x;
  nan_state.velocity.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(unscentedPropagateNavState(nan_state, P, s).ok);
}
