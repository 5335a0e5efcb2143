// The node manifold and the residuals of the sliding-window graph: round trips, Jacobians
// against finite differences on the manifold, the IMU factor against ImuPreintegration's own
// residual, and hand-computed pose errors.
#include "dynamic_fusion_slam/core/fusion/graph_factors.h"
#include "dynamic_fusion_slam/core/fusion/graph_node.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

using namespace dynamic_fusion_slam::core;

namespace {

NavState someState(double t, double k) {
  NavState s;
  s.t = t;
  s.pose.linear() = expSO3(Vec3(0.1 * k, -0.2, 0.3 + k));
  s.pose.translation() = Vec3(1.0 + k, -2.0, 0.5);
  s.velocity = Vec3(0.5, 0.1 * k, -0.05);
  s.gyro_bias = Vec3(0.01, -0.02, 0.005);
  s.accel_bias = Vec3(0.1, 0.05, -0.08);
  return s;
}

/// Tangent-space Jacobian of @p cost by central differences through the manifold, compared
/// with the cost's own (ambient) Jacobian times PlusJacobian.
void expectJacobiansMatch(const ceres::CostFunction& cost, std::vector<NodeBlock> blocks) {
  NavStateManifold m;
  const int nr = cost.num_residuals();
  std::vector<double*> ptr;
  for (auto& b : blocks) ptr.push_back(b.data());
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, kNodeSize, Eigen::RowMajor>> J(blocks.size());
  std::vector<double*> jp;
  for (auto& j : J) {
    j.resize(nr, kNodeSize);
    jp.push_back(j.data());
  }
  Eigen::VectorXd r(nr);
  ASSERT_TRUE(cost.Evaluate(ptr.data(), r.data(), jp.data()));
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    Eigen::Matrix<double, kNodeSize, kNodeTangent, Eigen::RowMajor> P;
    m.PlusJacobian(blocks[k].data(), P.data());
    const Eigen::MatrixXd analytic = J[k] * P;
    Eigen::MatrixXd numeric(nr, kNodeTangent);
    const double h = 1e-6;
    for (int c = 0; c < kNodeTangent; ++c) {
      Vec15 d = Vec15::Zero();
      d[c] = h;
      NodeBlock plus, minus;
      m.Plus(blocks[k].data(), d.data(), plus.data());
      d[c] = -h;
      m.Plus(blocks[k].data(), d.data(), minus.data());
      std::vector<double*> pp = ptr, pm = ptr;
      pp[k] = plus.data();
      pm[k] = minus.data();
      Eigen::VectorXd rp(nr), rm(nr);
      cost.Evaluate(pp.data(), rp.data(), nullptr);
      cost.Evaluate(pm.data(), rm.data(), nullptr);
      numeric.col(c) = (rp - rm) / (2 * h);
    }
    EXPECT_LT((analytic - numeric).norm(), 1e-5 * std::max(1.0, numeric.norm()))
        << "block " << k << "\nanalytic\n" << analytic << "\nnumeric\n" << numeric;
  }
}

}  // namespace

TEST(GraphNode, PackUnpackRoundTrip) {
  const NavState s = someState(2.0, 0.4);
  const NodeBlock b = packNode(s);
  const NavState u = unpackNode(b.data(), 2.0);
  EXPECT_LT((u.pose.matrix() - s.pose.matrix()).norm(), 1e-12);
  EXPECT_LT((u.velocity - s.velocity).norm(), 1e-15);
  EXPECT_LT((u.gyro_bias - s.gyro_bias).norm(), 1e-15);
  EXPECT_LT((u.accel_bias - s.accel_bias).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(u.t, 2.0);
}

TEST(GraphNode, PlusMinusAreInverseAndRightPerturbation) {
  NavStateManifold m;
  const NodeBlock x = packNode(someState(0.0, 0.2));
  Vec15 d;
  d << 0.1, -0.2, 0.3, 0.05, -0.02, 0.04, 0.3, 0.2, 0.1, 1e-3, -2e-3, 3e-3, 0.01, 0.02, -0.03;
  NodeBlock y;
  ASSERT_TRUE(m.Plus(x.data(), d.data(), y.data()));
  Vec15 back;
  ASSERT_TRUE(m.Minus(y.data(), x.data(), back.data()));
  EXPECT_LT((back - d).norm(), 1e-12);
  // Rotation is R Exp(dphi), as in navStateRetract.
  const Mat3 R = unpackNode(x.data(), 0).pose.linear() * expSO3(d.segment<3>(kErrR));
  EXPECT_LT((unpackNode(y.data(), 0).pose.linear() - R).norm(), 1e-12);
  // PlusJacobian by finite differences.
  Eigen::Matrix<double, kNodeSize, kNodeTangent, Eigen::RowMajor> P;
  m.PlusJacobian(x.data(), P.data());
  for (int c = 0; c < kNodeTangent; ++c) {
    Vec15 e = Vec15::Zero();
    e[c] = 1e-7;
    NodeBlock xp;
    m.Plus(x.data(), e.data(), xp.data());
    for (int r = 0; r < kNodeSize; ++r) EXPECT_NEAR((xp[r] - x[r]) / 1e-7, P(r, c), 1e-6);
  }
  // MinusJacobian is the left inverse of PlusJacobian at x.
  Eigen::Matrix<double, kNodeTangent, kNodeSize, Eigen::RowMajor> M;
  m.MinusJacobian(x.data(), M.data());
  EXPECT_LT((M * P - Mat15::Identity()).norm(), 1e-12);
}

TEST(GraphFactors, SqrtInformationWhitens) {
  Mat6 C;
  C.setIdentity();
  C(0, 0) = 4.0;
  C(0, 1) = C(1, 0) = 0.5;
  C(5, 5) = 1e-4;
  const Eigen::MatrixXd S = sqrtInformation(C);
  ASSERT_EQ(S.rows(), 6);
  EXPECT_LT((S.transpose() * S - Eigen::MatrixXd(C.inverse())).norm(), 1e-9);
  EXPECT_EQ(sqrtInformation(Eigen::MatrixXd::Constant(3, 3, std::nan(""))).size(), 0);
  EXPECT_EQ(sqrtInformation(Eigen::MatrixXd::Zero(3, 3)).size(), 0);
  // Semi-definite: still a usable square root.
  Eigen::Matrix3d semi = Eigen::Matrix3d::Zero();
  semi(0, 0) = 1.0;
  EXPECT_EQ(sqrtInformation(semi).rows(), 3);
}

TEST(GraphFactors, RelativePoseErrorHandValues) {
  Pose3 Ta = Pose3::Identity();
  Pose3 Tb = Pose3::Identity();
  Tb.translation() = Vec3(1.0, 0.0, 0.0);
  Pose3 Z = Pose3::Identity();
  Z.translation() = Vec3(0.9, 0.0, 0.0);
  Vec6 e = relativePoseError(Z, Ta, Tb);
  EXPECT_NEAR(e[0], 0.1, 1e-12);
  EXPECT_NEAR(e.tail<5>().norm(), 0.0, 1e-12);
  // A measured yaw of 0.1 rad while the nodes did not turn: rotation error -0.1 about z, and
  // the translation error expressed in the measured end frame.
  Z.linear() = expSO3(Vec3(0, 0, 0.1));
  e = relativePoseError(Z, Ta, Tb);
  EXPECT_NEAR(e[5], -0.1, 1e-12);
  const Vec3 te = Z.linear().transpose() * (Vec3(1.0, 0, 0) - Vec3(0.9, 0, 0));
  EXPECT_LT((e.head<3>() - te).norm(), 1e-12);
}

TEST(GraphFactors, RelativeFactorZeroAtTruthAndJacobians) {
  const NavState a = someState(0.0, 0.1), b = someState(0.1, 0.3);
  const Pose3 Z = a.pose.inverse() * b.pose;
  Mat6 C = Mat6::Identity() * 1e-4;
  std::unique_ptr<ceres::CostFunction> f(makeRelativePoseFactor(Z, C));
  ASSERT_TRUE(f);
  NodeBlock xa = packNode(a), xb = packNode(b);
  const double* p[] = {xa.data(), xb.data()};
  Eigen::Matrix<double, 6, 1> r;
  ASSERT_TRUE(f->Evaluate(p, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-9);
  // Whitening: a 1 cm error with sigma 1 cm is one standard deviation.
  Pose3 Z2 = Z;
  Z2.translation() += Z.linear() * Vec3(0.01, 0, 0);
  std::unique_ptr<ceres::CostFunction> g(makeRelativePoseFactor(Z2, C));
  ASSERT_TRUE(g->Evaluate(p, r.data(), nullptr));
  EXPECT_NEAR(r.norm(), 1.0, 1e-6);
  expectJacobiansMatch(*g, {xa, xb});
  EXPECT_EQ(makeRelativePoseFactor(Z, Mat6::Constant(std::nan(""))), nullptr);
}

TEST(GraphFactors, AnchoredFactorEqualsRelativeWithConstantStart) {
  const NavState a = someState(0.0, 0.1), b = someState(0.1, 0.3);
  Pose3 Z = a.pose.inverse() * b.pose;
  Z.translation() += Vec3(0.02, -0.01, 0.03);
  const Mat6 C = Mat6::Identity() * 1e-3;
  std::unique_ptr<ceres::CostFunction> rel(makeRelativePoseFactor(Z, C));
  std::unique_ptr<ceres::CostFunction> anc(makeAnchoredPoseFactor(a.pose, Z, C));
  NodeBlock xa = packNode(a), xb = packNode(b);
  const double* p2[] = {xa.data(), xb.data()};
  const double* p1[] = {xb.data()};
  Eigen::Matrix<double, 6, 1> r1, r2;
  rel->Evaluate(p2, r2.data(), nullptr);
  anc->Evaluate(p1, r1.data(), nullptr);
  EXPECT_LT((r1 - r2).norm(), 1e-12);
  expectJacobiansMatch(*anc, {xb});
}

TEST(GraphFactors, ImuFactorMatchesPreintegrationResidual) {
  NavState a = someState(0.0, 0.0);
  PreintegrationOptions o;
  ImuPreintegration pre(o, a.gyro_bias, a.accel_bias);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(pre.integrate(Vec3(0.1 + 0.01 * n(rng), -0.2, 0.3),
                              Vec3(0.5, 0.2 * n(rng), 9.81), 0.005));
  }
  NavState b = pre.predict(a);
  std::unique_ptr<ceres::CostFunction> f(makeImuFactor(pre));
  ASSERT_TRUE(f);
  NodeBlock xa = packNode(a), xb = packNode(b);
  const double* p[] = {xa.data(), xb.data()};
  Eigen::Matrix<double, 15, 1> r;
  ASSERT_TRUE(f->Evaluate(p, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-6);  // zero at the prediction
  // Away from it: sqrt_info * residual15, biases included (first-order bias correction).
  b.pose.translation() += Vec3(0.01, -0.02, 0.005);
  b.velocity += Vec3(0.05, 0.0, -0.02);
  b.gyro_bias += Vec3(1e-3, 0, 0);
  a.accel_bias += Vec3(0.01, 0, 0);
  xa = packNode(a);
  xb = packNode(b);
  ASSERT_TRUE(f->Evaluate(p, r.data(), nullptr));
  const Eigen::MatrixXd S = sqrtInformation(pre.covariance15());
  EXPECT_LT((r - S * pre.residual15(a, b)).norm(), 1e-6 * r.norm());
  expectJacobiansMatch(*f, {xa, xb});
  // Covariance scale 4 halves the whitened residual; bias hold scales only the bias rows.
  std::unique_ptr<ceres::CostFunction> f4(makeImuFactor(pre, 4.0));
  Eigen::Matrix<double, 15, 1> r4;
  f4->Evaluate(p, r4.data(), nullptr);
  EXPECT_LT((r4 - 0.5 * r).norm(), 1e-9 * r.norm());
  EXPECT_EQ(makeImuFactor(pre, 0.0), nullptr);
}

TEST(GraphFactors, MotionModelAndVelocityDecay) {
  NavState a = someState(0.0, 0.0);
  NavState b = a;
  b.pose.translation() += a.velocity * 0.1;
  std::unique_ptr<ceres::CostFunction> f(makeMotionModelFactor(0.1, MotionModelSigmas()));
  ASSERT_TRUE(f);
  NodeBlock xa = packNode(a), xb = packNode(b);
  const double* p[] = {xa.data(), xb.data()};
  Eigen::Matrix<double, 15, 1> r;
  f->Evaluate(p, r.data(), nullptr);
  EXPECT_LT(r.norm(), 1e-9);  // constant velocity costs nothing
  expectJacobiansMatch(*f, {xa, xb});
  EXPECT_EQ(makeMotionModelFactor(0.0, MotionModelSigmas()), nullptr);
  // Decay along x only: v_b = retain * v_a on x is free, any y difference is not penalised.
  Mat3 U = Mat3::Zero();
  U(0, 0) = 1.0;
  std::unique_ptr<ceres::CostFunction> d(makeVelocityDecayFactor(U, 0.5, 0.1));
  b.velocity = Vec3(0.5 * a.velocity.x(), a.velocity.y() + 1.0, 0.0);
  xb = packNode(b);
  Eigen::Vector3d rd;
  d->Evaluate(p, rd.data(), nullptr);
  EXPECT_LT(rd.norm(), 1e-12);
  b.velocity.x() = a.velocity.x();  // no decay: residual (v - 0.5 v) / 0.1
  xb = packNode(b);
  d->Evaluate(p, rd.data(), nullptr);
  EXPECT_NEAR(rd.x(), 0.5 * a.velocity.x() / 0.1, 1e-12);
}

TEST(GraphFactors, PoseFactorsDifferentiateThePoseHeadOnly) {
  // The pose factors' Jacobians over a node's velocity and biases are exactly zero, and one
  // block's Jacobian can be asked for alone (Ceres does so for a block held constant).
  const NavState a = someState(0.0, 0.1), b = someState(0.1, 0.3);
  Pose3 Z = a.pose.inverse() * b.pose;
  Z.translation() += Vec3(0.02, -0.01, 0.03);
  std::unique_ptr<ceres::CostFunction> rel(makeRelativePoseFactor(Z, Mat6::Identity() * 1e-3));
  NodeBlock xa = packNode(a), xb = packNode(b);
  const double* p[] = {xa.data(), xb.data()};
  using Jac = Eigen::Matrix<double, 6, kNodeSize, Eigen::RowMajor>;
  Jac Ja = Jac::Constant(7.0), Jb = Jac::Constant(7.0), Jb_alone = Jac::Constant(7.0);
  double* both[] = {Ja.data(), Jb.data()};
  double* only_b[] = {nullptr, Jb_alone.data()};
  Eigen::Matrix<double, 6, 1> r, r_alone, r_plain;
  ASSERT_TRUE(rel->Evaluate(p, r.data(), both));
  ASSERT_TRUE(rel->Evaluate(p, r_alone.data(), only_b));
  ASSERT_TRUE(rel->Evaluate(p, r_plain.data(), nullptr));
  EXPECT_EQ(Ja.rightCols<kNodeSize - kNodeV>().norm(), 0.0);
  EXPECT_EQ(Jb.rightCols<kNodeSize - kNodeV>().norm(), 0.0);
  EXPECT_GT(Ja.leftCols<kNodeV>().norm(), 0.0);
  EXPECT_EQ((Jb_alone - Jb).norm(), 0.0);
  EXPECT_EQ((r_alone - r).norm(), 0.0);
  EXPECT_LT((r_plain - r).norm(), 1e-12);  // evaluated in doubles, not Jets
  std::unique_ptr<ceres::CostFunction> anc(makeAnchoredPoseFactor(a.pose, Z, Mat6::Identity()));
  ASSERT_EQ(anc->parameter_block_sizes().size(), 1u);
  EXPECT_EQ(anc->parameter_block_sizes()[0], kNodeSize);
  Jac J1 = Jac::Constant(7.0);
  double* one[] = {J1.data()};
  const double* p1[] = {xb.data()};
  ASSERT_TRUE(anc->Evaluate(p1, r.data(), one));
  EXPECT_EQ(J1.rightCols<kNodeSize - kNodeV>().norm(), 0.0);
  EXPECT_GT(J1.leftCols<kNodeV>().norm(), 0.0);
}
