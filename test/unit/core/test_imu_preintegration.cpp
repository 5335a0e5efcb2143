// IMU preintegration against analytic motion, numerical Jacobians, Monte-Carlo noise and bad input.
#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace dynamic_fusion_slam::core;

namespace {

ImuSample sample(double t, const Vec3& gyro, const Vec3& accel) {
  ImuSample s;
  s.t = t;
  s.gyro = gyro;
  s.accel = accel;
  return s;
}

// Analytic motion: constant body rate w0, R(t) = R0 Exp(w0 t), p(t) = helix.
struct Motion {
  Vec3 w0 = Vec3(0.3, -0.2, 0.8);
  Mat3 R0 = expSO3(Vec3(0.1, 0.2, -0.3));
  Mat3 R(double t) const { return R0 * expSO3(w0 * t); }
  Vec3 p(double t) const { return Vec3(std::sin(t), std::cos(1.3 * t), 0.2 * t * t); }
  Vec3 v(double t) const { return Vec3(std::cos(t), -1.3 * std::sin(1.3 * t), 0.4 * t); }
  Vec3 a(double t) const { return Vec3(-std::sin(t), -1.69 * std::cos(1.3 * t), 0.4); }
  ImuSample imu(double t, const Vec3& bg = Vec3::Zero(), const Vec3& ba = Vec3::Zero()) const {
    return sample(t, w0 + bg, R(t).transpose() * (a(t) - Vec3(0, 0, -kGravity)) + ba);
  }
  NavState state(double t, const Vec3& bg = Vec3::Zero(), const Vec3& ba = Vec3::Zero()) const {
    NavState s;
    s.t = t;
    s.pose.linear() = R(t);
    s.pose.translation() = p(t);
    s.velocity = v(t);
    s.gyro_bias = bg;
    s.accel_bias = ba;
    return s;
  }
};

std::vector<ImuSample> motionSamples(const Motion& m, double t0, double t1, double dt,
                                     const Vec3& bg = Vec3::Zero(), const Vec3& ba = Vec3::Zero()) {
  std::vector<ImuSample> out;
  const int n = static_cast<int>(std::lround((t1 - t0) / dt));
  for (int k = 0; k <= n; ++k) out.push_back(m.imu(t0 + k * dt, bg, ba));
  return out;
}

ImuPreintegration integrateAll(const std::vector<ImuSample>& s, const Vec3& bg, const Vec3& ba,
                               const PreintegrationOptions& o = PreintegrationOptions()) {
  ImuPreintegration pre(o, bg, ba);
  for (std::size_t k = 1; k < s.size(); ++k) EXPECT_TRUE(pre.integrateSamples(s[k - 1], s[k]));
  return pre;
}

double rotErr(const Mat3& A, const Mat3& B) { return logSO3(A.transpose() * B).norm(); }

}  // namespace

TEST(ImuPreintegration, RightJacobianMatchesDefinition) {
  const Vec3 w(0.4, -0.3, 0.9);
  const Mat3 Jr = rightJacobianSO3(w);
  for (int i = 0; i < 3; ++i) {
    Vec3 d = Vec3::Zero();
    d[i] = 1e-6;
    const Vec3 num = logSO3(expSO3(w).transpose() * expSO3(w + d)) / 1e-6;
    EXPECT_NEAR((num - Jr.col(i)).norm(), 0.0, 1e-5);
  }
  EXPECT_NEAR((rightJacobianInverseSO3(w) * Jr - Mat3::Identity()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((rightJacobianSO3(Vec3(1e-9, 0, 0)) - Mat3::Identity()).norm(), 0.0, 1e-8);
}

TEST(ImuPreintegration, AtRestLevelDeltas) {
  ImuPreintegration pre;
  const Vec3 f(0, 0, kGravity);
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(pre.integrate(Vec3::Zero(), f, 0.005));
  EXPECT_NEAR(pre.deltaTime(), 1.0, 1e-12);
  EXPECT_EQ(pre.sampleCount(), 200);
  EXPECT_NEAR((pre.deltaV() - Vec3(0, 0, kGravity)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((pre.deltaP() - Vec3(0, 0, 0.5 * kGravity)).norm(), 0.0, 1e-12);
  const NavState s = pre.predict(NavState());
  EXPECT_NEAR(s.pose.translation().norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.velocity.norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.t, 1.0, 1e-12);
}

TEST(ImuPreintegration, ConstantRateGivesExactRotation) {
  ImuPreintegration pre;
  const Vec3 w(0.0, 0.0, 0.5);
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(pre.integrate(w, Vec3::Zero(), 0.01));
  EXPECT_NEAR(rotErr(pre.deltaR(), expSO3(w * 1.0)), 0.0, 1e-12);
}

TEST(ImuPreintegration, PredictsAnalyticMotion) {
  const Motion m;
  const std::vector<ImuSample> s = motionSamples(m, 0.0, 1.0, 0.001);
  const ImuPreintegration pre = integrateAll(s, Vec3::Zero(), Vec3::Zero());
  const NavState pred = pre.predict(m.state(0.0));
  const NavState truth = m.state(1.0);
  EXPECT_NEAR((pred.pose.translation() - truth.pose.translation()).norm(), 0.0, 1e-5);
  EXPECT_NEAR((pred.velocity - truth.velocity).norm(), 0.0, 1e-5);
  EXPECT_NEAR(rotErr(pred.pose.linear(), truth.pose.linear()), 0.0, 1e-9);
  // Same answer as the strapdown integrator, which integrates in the world frame.
  NavState sd = m.state(0.0);
  for (std::size_t k = 1; k < s.size(); ++k) ASSERT_TRUE(strapdownStep(sd, s[k - 1], s[k]));
  EXPECT_NEAR((sd.pose.translation() - pred.pose.translation()).norm(), 0.0, 1e-5);
  // Zero residual at the prediction and at the truth (to integration accuracy).
  EXPECT_NEAR(pre.residual(m.state(0.0), pred).norm(), 0.0, 1e-9);
  EXPECT_LT(pre.residual(m.state(0.0), truth).norm(), 2e-5);
}

TEST(ImuPreintegration, BiasedSamplesWithKnownBiasReproduceMotion) {
  const Motion m;
  const Vec3 bg(0.01, -0.02, 0.015), ba(0.1, -0.05, 0.2);
  const std::vector<ImuSample> s = motionSamples(m, 0.0, 0.5, 0.005, bg, ba);
  // Linearised at zero bias, corrected to the true bias at first order.
  const ImuPreintegration pre = integrateAll(s, Vec3::Zero(), Vec3::Zero());
  const NavState pred = pre.predict(m.state(0.0, bg, ba));
  const NavState truth = m.state(0.5, bg, ba);
  EXPECT_LT((pred.pose.translation() - truth.pose.translation()).norm(), 2e-4);
  EXPECT_LT(rotErr(pred.pose.linear(), truth.pose.linear()), 1e-5);
  // Uncorrected it would be off by about 1/2 ba t^2 = 2.9 cm.
  const NavState raw = pre.predict(m.state(0.0));
  EXPECT_GT((raw.pose.translation() - truth.pose.translation()).norm(), 0.02);
  // Re-integrated at the true bias: exact again.
  ImuPreintegration re = pre;
  ASSERT_TRUE(re.repropagate(bg, ba));
  const NavState pred2 = re.predict(m.state(0.0, bg, ba));
  EXPECT_LT((pred2.pose.translation() - truth.pose.translation()).norm(), 5e-5);
}

TEST(ImuPreintegration, BiasJacobiansMatchFiniteDifferences) {
  const Motion m;
  const std::vector<ImuSample> s = motionSamples(m, 0.0, 0.5, 0.005);
  const Vec3 bg0(0.01, 0.0, -0.01), ba0(0.05, 0.02, -0.03);
  const ImuPreintegration pre = integrateAll(s, bg0, ba0);
  const double eps = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Vec3 bg = bg0, ba = ba0;
    if (i < 3) bg[i] += eps; else ba[i - 3] += eps;
    const ImuPreintegration p2 = integrateAll(s, bg, ba);
    const Vec3 dphi = logSO3(pre.deltaR().transpose() * p2.deltaR()) / eps;
    const Vec3 dv = (p2.deltaV() - pre.deltaV()) / eps;
    const Vec3 dp = (p2.deltaP() - pre.deltaP()) / eps;
    const Vec3 jr = i < 3 ? Vec3(pre.dRdBg().col(i)) : Vec3(Vec3::Zero());
    const Vec3 jv = i < 3 ? Vec3(pre.dVdBg().col(i)) : Vec3(pre.dVdBa().col(i - 3));
    const Vec3 jp = i < 3 ? Vec3(pre.dPdBg().col(i)) : Vec3(pre.dPdBa().col(i - 3));
    EXPECT_NEAR((dphi - jr).norm(), 0.0, 1e-5 * std::max(1.0, jr.norm())) << "column " << i;
    EXPECT_NEAR((dv - jv).norm(), 0.0, 1e-5 * std::max(1.0, jv.norm())) << "column " << i;
    EXPECT_NEAR((dp - jp).norm(), 0.0, 1e-5 * std::max(1.0, jp.norm())) << "column " << i;
  }
  // First-order correction error is second order in the bias change.
  const Vec3 dbg(2e-3, -1e-3, 1e-3), dba(2e-2, 1e-2, -1e-2);
  const ImuPreintegration exact = integrateAll(s, bg0 + dbg, ba0 + dba);
  const PreintegratedDelta c = pre.correctedDelta(bg0 + dbg, ba0 + dba);
  const double err_p = (c.p - exact.deltaP()).norm();
  EXPECT_LT(err_p, 3e-6);
  EXPECT_LT((c.v - exact.deltaV()).norm(), 1e-5);
  EXPECT_LT(rotErr(c.R, exact.deltaR()), 1e-6);
  // Halving the bias change divides the error by about four.
  const ImuPreintegration half = integrateAll(s, bg0 + 0.5 * dbg, ba0 + 0.5 * dba);
  const double err_half = (pre.correctedDelta(bg0 + 0.5 * dbg, ba0 + 0.5 * dba).p - half.deltaP()).norm();
  EXPECT_NEAR(err_p / err_half, 4.0, 0.5);
}

TEST(ImuPreintegration, StateTransitionMatchesFiniteDifferences) {
  const Motion m;
  const std::vector<ImuSample> s = motionSamples(m, 0.0, 0.4, 0.005);
  const ImuPreintegration pre = integrateAll(s, Vec3(0.01, 0, 0), Vec3(0, 0.02, 0));
  NavState xi = m.state(0.0, Vec3(0.012, 0.001, 0), Vec3(0.01, 0.02, 0));
  const Mat15 F = pre.stateTransition(xi);
  const NavState xj = pre.predict(xi);
  const double eps = 1e-6;
  for (int c = 0; c < 15; ++c) {
    NavState x = xi;
    const Vec3 d = Vec3::Unit(c % 3) * eps;
    if (c < 3) x.pose.translation() += d;
    else if (c < 6) x.pose.linear() = xi.pose.linear() * expSO3(d);
    else if (c < 9) x.velocity += d;
    else if (c < 12) x.gyro_bias += d;
    else x.accel_bias += d;
    const NavState y = pre.predict(x);
    Vec15 e;
    e.segment<3>(kErrP) = y.pose.translation() - xj.pose.translation();
    e.segment<3>(kErrR) = logSO3(xj.pose.linear().transpose() * y.pose.linear());
    e.segment<3>(kErrV) = y.velocity - xj.velocity;
    e.segment<3>(kErrBg) = y.gyro_bias - xj.gyro_bias;
    e.segment<3>(kErrBa) = y.accel_bias - xj.accel_bias;
    EXPECT_NEAR((e / eps - F.col(c)).norm(), 0.0, 1e-5 * std::max(1.0, F.col(c).norm())) << c;
  }
}

TEST(ImuPreintegration, ResidualIsThePerturbationOfStateJ) {
  const Motion m;
  const std::vector<ImuSample> s = motionSamples(m, 0.0, 0.5, 0.005);
  const ImuPreintegration pre = integrateAll(s, Vec3::Zero(), Vec3::Zero());
  const NavState xi = m.state(0.0);
  NavState xj = pre.predict(xi);
  const Vec3 dp(0.01, -0.02, 0.03), dphi(0.001, 0.002, -0.003), dv(0.1, 0.0, -0.1);
  xj.pose.translation() += dp;
  xj.pose.linear() = xj.pose.linear() * expSO3(dphi);
  xj.velocity += dv;
  xj.gyro_bias += Vec3(1e-3, 0, 0);
  const Vec15 r = pre.residual15(xi, xj);
  const Mat3 RiT = xi.pose.linear().transpose();
  EXPECT_NEAR((r.segment<3>(kErrP) - RiT * dp).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.segment<3>(kErrR) - dphi).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.segment<3>(kErrV) - RiT * dv).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.segment<3>(kErrBg) - Vec3(1e-3, 0, 0)).norm(), 0.0, 1e-15);
}

TEST(ImuPreintegration, CovarianceMatchesMonteCarlo) {
  const Motion m;
  const std::vector<ImuSample> clean = motionSamples(m, 0.0, 0.5, 0.005);
  PreintegrationOptions o;
  o.gyro_noise_density = 0.01;   // large, to dominate integration error
  o.accel_noise_density = 0.1;
  o.gyro_random_walk = 0.0;
  o.accel_random_walk = 0.0;
  o.keep_measurements = false;
  ImuPreintegration ref(o);
  for (std::size_t k = 1; k < clean.size(); ++k)
    ASSERT_TRUE(ref.integrate(clean[k - 1].gyro, clean[k - 1].accel, 0.005));
  const double dt = 0.005;
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  const int runs = 3000;
  Mat9 C = Mat9::Zero();
  for (int r = 0; r < runs; ++r) {
    ImuPreintegration p(o);
    for (std::size_t k = 1; k < clean.size(); ++k) {
      const Vec3 ng(n01(rng), n01(rng), n01(rng)), na(n01(rng), n01(rng), n01(rng));
      p.integrate(clean[k - 1].gyro + ng * o.gyro_noise_density / std::sqrt(dt),
                  clean[k - 1].accel + na * o.accel_noise_density / std::sqrt(dt), dt);
    }
    Vec9 e;
    e.segment<3>(kErrP) = p.deltaP() - ref.deltaP();
    e.segment<3>(kErrR) = logSO3(ref.deltaR().transpose() * p.deltaR());
    e.segment<3>(kErrV) = p.deltaV() - ref.deltaV();
    C += e * e.transpose() / runs;
  }
  const Mat9 P = ref.covariance9();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(C(i, i) / P(i, i), 1.0, 0.1) << "diag " << i;
  // Position-velocity and rotation-velocity correlations.
  for (const auto& ij : {std::pair<int, int>{0, 6}, {3 + 0, 6 + 1}, {3 + 1, 6 + 0}}) {
    const double rho_mc = C(ij.first, ij.second) / std::sqrt(C(ij.first, ij.first) * C(ij.second, ij.second));
    const double rho = P(ij.first, ij.second) / std::sqrt(P(ij.first, ij.first) * P(ij.second, ij.second));
    EXPECT_NEAR(rho_mc, rho, 0.06) << ij.first << "," << ij.second;
  }
}

TEST(ImuPreintegration, CovarianceGrowsAndIncludesBiasWalk) {
  ImuPreintegration pre;
  double last = 0.0;
  for (int k = 0; k < 100; ++k) {
    ASSERT_TRUE(pre.integrate(Vec3(0.1, 0, 0), Vec3(0, 0, kGravity), 0.005));
    const double tr = pre.covariance15().trace();
    EXPECT_GT(tr, last);
    last = tr;
  }
  const PreintegrationOptions o;
  EXPECT_NEAR(pre.covariance15()(kErrBg, kErrBg), o.gyro_random_walk * o.gyro_random_walk * 0.5, 1e-15);
  // Rotation variance ~ sigma_g^2 t.
  EXPECT_NEAR(pre.covariance9()(kErrR, kErrR) / (o.gyro_noise_density * o.gyro_noise_density * 0.5), 1.0, 0.01);
  Eigen::SelfAdjointEigenSolver<Mat15> es(pre.covariance15());
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

TEST(ImuPreintegration, RefusesBadInputAndStaysUnchanged) {
  ImuPreintegration pre;
  ASSERT_TRUE(pre.integrate(Vec3(0.1, 0, 0), Vec3(0, 0, kGravity), 0.005));
  const Vec3 p0 = pre.deltaP();
  const Mat15 c0 = pre.covariance15();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::string why;
  EXPECT_FALSE(pre.integrate(Vec3::Zero(), Vec3::Zero(), 0.0, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_FALSE(pre.integrate(Vec3::Zero(), Vec3::Zero(), -0.01, &why));
  EXPECT_FALSE(pre.integrate(Vec3(nan, 0, 0), Vec3::Zero(), 0.005, &why));
  EXPECT_FALSE(pre.integrate(Vec3::Zero(), Vec3::Zero(), nan, &why));
  EXPECT_FALSE(pre.integrate(Vec3::Zero(), Vec3(0, 0, 1e4), 0.005, &why));
  EXPECT_FALSE(pre.integrate(Vec3::Zero(), Vec3::Zero(), 0.5, &why));
  EXPECT_NE(why.find("gap"), std::string::npos) << why;
  EXPECT_FALSE(pre.integrateSamples(sample(1.0, Vec3::Zero(), Vec3::Zero()),
                                    sample(0.99, Vec3::Zero(), Vec3::Zero()), &why));
  EXPECT_EQ(pre.sampleCount(), 1);
  EXPECT_EQ(pre.deltaP(), p0);
  EXPECT_EQ(pre.covariance15(), c0);

  // integrateInterval is all or nothing: a NaN in the middle or a gap refuses the interval.
  std::vector<ImuSample> s;
  for (int k = 0; k <= 20; ++k) s.push_back(sample(k * 0.005, Vec3::Zero(), Vec3(0, 0, kGravity)));
  std::vector<ImuSample> bad = s;
  bad[10].accel.x() = nan;
  EXPECT_FALSE(pre.integrateInterval(bad, 0.0, 0.1, &why));
  std::vector<ImuSample> gap = s;
  gap.erase(gap.begin() + 5, gap.begin() + 18);
  EXPECT_FALSE(pre.integrateInterval(gap, 0.0, 0.1, &why));
  EXPECT_FALSE(pre.integrateInterval(s, 0.0, 0.2, &why));  // not covered
  EXPECT_FALSE(pre.integrateInterval({}, 0.0, 0.1, &why));
  EXPECT_EQ(pre.sampleCount(), 1);
  EXPECT_TRUE(pre.covariance15().allFinite());
  EXPECT_TRUE(pre.integrateInterval(s, 0.0, 0.1, &why)) << why;
  EXPECT_EQ(pre.sampleCount(), 21);
}

TEST(ImuPreintegration, SliceInterpolatesEnds) {
  std::vector<ImuSample> s;
  for (int k = 0; k <= 10; ++k) s.push_back(sample(k * 0.01, Vec3(k, 0, 0), Vec3(0, 0, 2.0 * k)));
  const std::vector<ImuSample> sl = sliceImuSamples(s, 0.015, 0.05);
  ASSERT_EQ(sl.size(), 5u);  // 0.015, 0.02, 0.03, 0.04, 0.05
  EXPECT_DOUBLE_EQ(sl.front().t, 0.015);
  EXPECT_NEAR(sl.front().gyro.x(), 1.5, 1e-12);
  EXPECT_NEAR(sl.front().accel.z(), 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(sl.back().t, 0.05);
  EXPECT_NEAR(sl.back().gyro.x(), 5.0, 1e-12);
  EXPECT_TRUE(sliceImuSamples(s, 0.05, 0.05).empty());
  EXPECT_TRUE(sliceImuSamples(s, -0.1, 0.05).empty());
  EXPECT_TRUE(sliceImuSamples(s, 0.05, 0.2).empty());
}

TEST(ImuPreintegration, SliceDoesNotInterpolateAcrossAGap) {
  // 100 Hz with a dropout from 0.03 to 0.09 s: an interval inside the dropout has no samples,
  // and ends interpolated between 0.03 and 0.09 would stand for the whole dropout.
  std::vector<ImuSample> s;
  for (int k = 0; k <= 12; ++k) {
    if (k > 3 && k < 9) continue;
    s.push_back(sample(k * 0.01, Vec3::Zero(), Vec3(0, 0, 9.0 + k)));
  }
  EXPECT_EQ(sliceImuSamples(s, 0.05, 0.06).size(), 2u);  // without a limit: interpolated
  EXPECT_TRUE(sliceImuSamples(s, 0.05, 0.06, 0.05).empty());
  EXPECT_TRUE(sliceImuSamples(s, 0.02, 0.10, 0.05).empty());  // spans it
  EXPECT_EQ(sliceImuSamples(s, 0.00, 0.03, 0.05).size(), 4u);  // before it: untouched
  EXPECT_EQ(sliceImuSamples(s, 0.095, 0.12, 0.05).size(), 4u);  // 0.095, 0.10, 0.11, 0.12
  PreintegrationOptions o;
  o.max_sample_interval = 0.05;
  ImuPreintegration pre(o, Vec3::Zero(), Vec3::Zero());
  std::string why;
  EXPECT_FALSE(pre.integrateInterval(s, 0.05, 0.06, &why));
  EXPECT_NE(why.find("gap"), std::string::npos) << why;
  EXPECT_EQ(pre.sampleCount(), 0);
  EXPECT_TRUE(pre.integrateInterval(s, 0.095, 0.12, &why)) << why;
}

TEST(ImuPreintegration, OptionsValidate) {
  PreintegrationOptions o;
  EXPECT_EQ(o.validate(), "");
  o.gyro_noise_density = -1.0;
  o.max_sample_interval = 0.0;
  const std::string e = o.validate();
  EXPECT_NE(e.find("gyro_noise_density"), std::string::npos);
  EXPECT_NE(e.find("max_sample_interval"), std::string::npos);
}
