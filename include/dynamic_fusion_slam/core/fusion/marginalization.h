/**
 * @file marginalization.h
 * @brief The marginalisation prior that keeps the sliding window bounded: when the oldest
 * node leaves, the factors touching it are linearised at the current estimate and the node is
 * eliminated by the Schur complement; what it knew about its neighbours stays as one linear
 * (Gaussian) prior factor on them.
 *
 * With the whitened residuals r_k and their tangent Jacobians J_k (robust losses applied to
 * first order: r and J scaled by sqrt(rho'(|r|^2))), H = sum J_k^T J_k and b = sum J_k^T r_k
 * split into the marginalised block m and the kept block k:
 *
 *     H* = H_kk - H_km H_mm^+ H_mk,        b* = b_k - H_km H_mm^+ b_m
 *
 * (H_mm^+ the pseudo-inverse with eigenvalues below kMarginalEigenFloor of the largest
 * dropped). With H* = V diag(s) V^T over its eigenvalues above the floor, the prior's
 * residual is r(x) = J0 (x [-] x0) + r0, J0 = diag(sqrt s) V^T, r0 = diag(1/sqrt s) V^T b*,
 * so 1/2 |r|^2 = 1/2 dx^T H* dx + dx^T b* + const. Its Jacobian w.r.t. the node block uses the
 * exact derivative of x [-] x0 (J_r^-1 of the rotation error), so it stays right away from the
 * linearisation point too. Nodes are graph_node.h blocks.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/graph_node.h"

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// Relative eigenvalue floor of the pseudo-inverse and of the prior's information.
constexpr double kMarginalEigenFloor = 1e-10;

/// One residual block as the marginalisation sees it (nothing owned).
struct ResidualTerm {
  const ceres::CostFunction* cost = nullptr;
  const ceres::LossFunction* loss = nullptr;  ///< may be null
  std::vector<double*> blocks;                ///< node blocks (kNodeSize each)
};

/// The linear prior of the file comment on a set of node blocks.
class MarginalizationPrior : public ceres::CostFunction {
 public:
  /// @p J0: m x 15K, @p r0: m, @p x0: the K node values it is linearised at.
  MarginalizationPrior(Eigen::MatrixXd J0, Eigen::VectorXd r0, std::vector<NodeBlock> x0);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  int nodes() const { return static_cast<int>(x0_.size()); }
  const Eigen::MatrixXd& jacobian() const { return J0_; }
  const Eigen::VectorXd& offset() const { return r0_; }
  /// H* = J0^T J0 (tangent information of the kept nodes at x0).
  Eigen::MatrixXd information() const { return J0_.transpose() * J0_; }

 private:
  Eigen::MatrixXd J0_;
  Eigen::VectorXd r0_;
  std::vector<NodeBlock> x0_;
};

/**
 * Eliminates the blocks @p marginalised from @p terms (which may also touch @p kept and no other
 * block) and returns the prior on @p kept (same order), linearised at their current values.
 * nullptr with the reason in @p why when a term cannot be evaluated, a block is unknown, the
 * kept set is empty, or nothing of the kept information is left.
 */
std::unique_ptr<MarginalizationPrior> marginalize(const std::vector<ResidualTerm>& terms,
                                                  const std::vector<double*>& marginalised,
                                                  const std::vector<double*>& kept,
                                                  std::string* why = nullptr);

}  // namespace core
}  // namespace dynamic_fusion_slam
