// The marginalisation prior: eliminating a node keeps exactly the information the others had
// about it (the prior's information equals the inverse of the full problem's marginal
// covariance of the kept nodes), the reduced problem has the same optimum, and bad input is
// refused.
#include "dynamic_fusion_slam/core/fusion/graph_factors.h"
#include "dynamic_fusion_slam/core/fusion/graph_node.h"
#include "dynamic_fusion_slam/core/fusion/marginalization.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <ceres/crs_matrix.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <memory>

using namespace dynamic_fusion_slam::core;

namespace {

NavState stateAt(double t) {
  NavState s;
  s.t = t;
  s.pose.linear() = expSO3(Vec3(0.0, 0.0, 0.3 * t));
  s.pose.translation() = Vec3(t, 0.2 * t * t, 0.0);
  s.velocity = Vec3(1.0, 0.4 * t, 0.0);
  return s;
}

Mat6 poseCov(double sp, double sr) {
  Mat6 C = Mat6::Identity() * sp * sp;
  C.bottomRightCorner<3, 3>() = Mat3::Identity() * sr * sr;
  return C;
}

/// Three nodes: a full prior on 0, motion models 0-1 and 1-2, relative poses 0-1, 1-2, 0-2
/// (slightly inconsistent, so the optimum has non-zero residuals).
struct Chain {
  std::vector<NodeBlock> x;
  std::unique_ptr<MarginalizationPrior> prior;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::pair<int, int>> links;  // -1: unary on the second
  NavStateManifold manifold;

  Chain() {
    for (int k = 0; k < 3; ++k) x.push_back(packNode(stateAt(0.1 * k)));
    Vec15 d;
    d << Vec3::Constant(1e-2), Vec3::Constant(1e-3), Vec3::Constant(0.1), Vec3::Constant(1e-2),
        Vec3::Constant(0.1);
    prior = std::make_unique<MarginalizationPrior>(
        sqrtInformation(Mat15(d.cwiseAbs2().asDiagonal())), Eigen::VectorXd::Zero(15),
        std::vector<NodeBlock>{x[0]});
    costs.emplace_back(makeMotionModelFactor(0.1, MotionModelSigmas()));
    links.push_back({0, 1});
    costs.emplace_back(makeMotionModelFactor(0.1, MotionModelSigmas()));
    links.push_back({1, 2});
    const auto rel = [&](int a, int b, const Vec3& bias) {
      Pose3 Z = stateAt(0.1 * a).pose.inverse() * stateAt(0.1 * b).pose;
      Z.translation() += bias;
      costs.emplace_back(makeRelativePoseFactor(Z, poseCov(0.01, 0.002)));
      links.push_back({a, b});
    };
    rel(0, 1, Vec3(0.004, 0, 0));
    rel(1, 2, Vec3(0, -0.003, 0));
    rel(0, 2, Vec3(0.002, 0.002, 0));
  }

  void addTo(ceres::Problem& p, bool with_node0) {
    for (int k = with_node0 ? 0 : 1; k < 3; ++k) p.AddParameterBlock(x[k].data(), kNodeSize, &manifold);
    if (with_node0) p.AddResidualBlock(prior.get(), nullptr, x[0].data());
    for (std::size_t i = 0; i < costs.size(); ++i) {
      if (!with_node0 && (links[i].first == 0 || links[i].second == 0)) continue;
      p.AddResidualBlock(costs[i].get(), nullptr, x[links[i].first].data(), x[links[i].second].data());
    }
  }
};

ceres::Problem::Options noOwnership() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

Eigen::MatrixXd information(ceres::Problem& p, const std::vector<double*>& order) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = order;
  ceres::CRSMatrix J;
  p.Evaluate(eo, nullptr, nullptr, nullptr, &J);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(J.num_rows, J.num_cols);
  for (int r = 0; r < J.num_rows; ++r)
    for (int k = J.rows[r]; k < J.rows[r + 1]; ++k) D(r, J.cols[k]) = J.values[k];
  return D.transpose() * D;
}

void solve(ceres::Problem& p) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 50;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary s;
  ceres::Solve(so, &p, &s);
}

}  // namespace

TEST(Marginalization, PriorCarriesTheMarginalInformation) {
  Chain c;
  ceres::Problem full(noOwnership());
  c.addTo(full, true);
  solve(full);
  const std::vector<double*> order = {c.x[0].data(), c.x[1].data(), c.x[2].data()};
  const Eigen::MatrixXd H = information(full, order);
  const Eigen::MatrixXd cov = H.inverse();
  const Eigen::MatrixXd expected = cov.bottomRightCorner(30, 30).inverse();

  std::vector<ResidualTerm> terms;
  terms.push_back({c.prior.get(), nullptr, {c.x[0].data()}});
  for (std::size_t i = 0; i < c.costs.size(); ++i) {
    if (c.links[i].first == 0) terms.push_back({c.costs[i].get(), nullptr, {c.x[0].data(), c.x[c.links[i].second].data()}});
  }
  std::string why;
  auto prior = marginalize(terms, {c.x[0].data()}, {c.x[1].data(), c.x[2].data()}, &why);
  ASSERT_TRUE(prior) << why;
  EXPECT_EQ(prior->nodes(), 2);
  // The prior plus the factors between the kept nodes give the full marginal information.
  ceres::Problem reduced(noOwnership());
  c.addTo(reduced, false);
  reduced.AddResidualBlock(prior.get(), nullptr, c.x[1].data(), c.x[2].data());
  const Eigen::MatrixXd Hr = information(reduced, {c.x[1].data(), c.x[2].data()});
  EXPECT_LT((Hr - expected).norm(), 1e-6 * expected.norm());

  // Same optimum from a perturbed start.
  const NodeBlock x1 = c.x[1], x2 = c.x[2];
  Vec15 d = Vec15::Constant(0.01);
  NavStateManifold m;
  m.Plus(x1.data(), d.data(), c.x[1].data());
  m.Plus(x2.data(), (-d).eval().data(), c.x[2].data());
  solve(reduced);
  Vec15 e1, e2;
  m.Minus(c.x[1].data(), x1.data(), e1.data());
  m.Minus(c.x[2].data(), x2.data(), e2.data());
  EXPECT_LT(e1.head<9>().norm(), 1e-6);
  EXPECT_LT(e2.head<9>().norm(), 1e-6);
}

TEST(Marginalization, RefusesBadInput) {
  Chain c;
  std::string why;
  EXPECT_FALSE(marginalize({}, {c.x[0].data()}, {}, &why));
  EXPECT_FALSE(why.empty());
  // A term touching a block outside both sets.
  std::vector<ResidualTerm> terms = {{c.costs[1].get(), nullptr, {c.x[1].data(), c.x[2].data()}}};
  EXPECT_FALSE(marginalize(terms, {c.x[0].data()}, {c.x[1].data()}, &why));
  // A block both kept and marginalised.
  EXPECT_FALSE(marginalize({}, {c.x[0].data()}, {c.x[0].data()}, &why));
  // Nothing links the kept node: no information left.
  terms = {{c.prior.get(), nullptr, {c.x[0].data()}}};
  EXPECT_FALSE(marginalize(terms, {c.x[0].data()}, {c.x[1].data()}, &why));
}
