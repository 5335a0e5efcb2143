#include "dynamic_fusion_slam/core/fusion/marginalization.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <map>

namespace dynamic_fusion_slam {
namespace core {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// d(x [-] x0) / dx for the ambient block x (15 x 16).
Eigen::Matrix<double, kNodeTangent, kNodeSize> minusDerivative(const double* x, const double* x0,
                                                               Vec15* dx) {
  NavStateManifold manifold;
  manifold.Minus(x, x0, dx->data());
  Eigen::Matrix<double, kNodeTangent, kNodeSize> M = Eigen::Matrix<double, kNodeTangent, kNodeSize>::Zero();
  M.block<3, 3>(kErrP, kNodeP).setIdentity();
  M.block<3, 3>(kErrV, kNodeV).setIdentity();
  M.block<3, 3>(kErrBg, kNodeBg).setIdentity();
  M.block<3, 3>(kErrBa, kNodeBa).setIdentity();
  // Log(q0^-1 (q Exp(d))) ~= phi + Jr^-1(phi) d, and d = 4 P(q)^T dq for a change dq of q.
  M.block<3, 4>(kErrR, kNodeQ) = rightJacobianInverseSO3(dx->segment<3>(kErrR)) * 4.0 *
                                 quaternionPlusJacobian(x + kNodeQ).transpose();
  return M;
}

/// Symmetric pseudo-inverse with the relative eigenvalue floor.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (A + A.transpose()));
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double floor = kMarginalEigenFloor * std::max(ev.maxCoeff(), 0.0);
  Eigen::VectorXd inv(ev.size());
  for (int i = 0; i < ev.size(); ++i) inv[i] = ev[i] > floor && ev[i] > 0.0 ? 1.0 / ev[i] : 0.0;
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace

MarginalizationPrior::MarginalizationPrior(Eigen::MatrixXd J0, Eigen::VectorXd r0,
                                           std::vector<NodeBlock> x0)
    : J0_(std::move(J0)), r0_(std::move(r0)), x0_(std::move(x0)) {
  set_num_residuals(static_cast<int>(r0_.size()));
  for (std::size_t i = 0; i < x0_.size(); ++i) mutable_parameter_block_sizes()->push_back(kNodeSize);
}

bool MarginalizationPrior::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const int K = nodes();
  Eigen::VectorXd dx(K * kNodeTangent);
  std::vector<Eigen::Matrix<double, kNodeTangent, kNodeSize>> M(K);
  for (int k = 0; k < K; ++k) {
    Vec15 d;
    M[k] = minusDerivative(parameters[k], x0_[k].data(), &d);
    dx.segment<kNodeTangent>(k * kNodeTangent) = d;
  }
  const int m = num_residuals();
  Eigen::Map<Eigen::VectorXd>(residuals, m) = J0_ * dx + r0_;
  if (jacobians) {
    for (int k = 0; k < K; ++k) {
      if (!jacobians[k]) continue;
      Eigen::Map<RowMajorMatrix>(jacobians[k], m, kNodeSize) =
          J0_.middleCols(k * kNodeTangent, kNodeTangent) * M[k];
    }
  }
  return true;
}

std::unique_ptr<MarginalizationPrior> marginalize(const std::vector<ResidualTerm>& terms,
                                                  const std::vector<double*>& marginalised,
                                                  const std::vector<double*>& kept,
                                                  std::string* why) {
  const auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return std::unique_ptr<MarginalizationPrior>();
  };
  if (kept.empty()) return fail("nothing to keep");
  std::map<const double*, int> index;  // block -> tangent offset (marginalised first)
  int offset = 0;
  for (double* b : marginalised) {
    index[b] = offset;
    offset += kNodeTangent;
  }
  const int nm = offset;
  for (double* b : kept) {
    if (index.count(b)) return fail("a block is both kept and marginalised");
    index[b] = offset;
    offset += kNodeTangent;
  }
  const int n = offset;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  NavStateManifold manifold;
  for (const auto& term : terms) {
    if (!term.cost) return fail("a term without cost function");
    const int nr = term.cost->num_residuals();
    const auto& sizes = term.cost->parameter_block_sizes();
    if (sizes.size() != term.blocks.size()) return fail("a term with the wrong block count");
    std::vector<RowMajorMatrix> Ja(term.blocks.size());
    std::vector<double*> jac_ptrs(term.blocks.size());
    for (std::size_t i = 0; i < term.blocks.size(); ++i) {
      if (sizes[i] != kNodeSize || !index.count(term.blocks[i])) {
        return fail("a term touches a block outside the marginalisation set");
      }
      Ja[i].resize(nr, kNodeSize);
      jac_ptrs[i] = Ja[i].data();
    }
    Eigen::VectorXd r(nr);
    if (!term.cost->Evaluate(term.blocks.data(), r.data(), jac_ptrs.data()) || !r.allFinite()) {
      return fail("a term could not be evaluated");
    }
    double scale = 1.0;
    if (term.loss) {
      double rho[3];
      term.loss->Evaluate(r.squaredNorm(), rho);
      scale = std::sqrt(std::max(rho[1], 0.0));
    }
    std::vector<Eigen::MatrixXd> Jt(term.blocks.size());
    for (std::size_t i = 0; i < term.blocks.size(); ++i) {
      Eigen::Matrix<double, kNodeSize, kNodeTangent, Eigen::RowMajor> P;
      manifold.PlusJacobian(term.blocks[i], P.data());
      Jt[i] = scale * (Ja[i] * P);
      if (!Jt[i].allFinite()) return fail("a term has a non-finite Jacobian");
    }
    r *= scale;
    for (std::size_t i = 0; i < term.blocks.size(); ++i) {
      const int oi = index[term.blocks[i]];
      g.segment(oi, kNodeTangent) += Jt[i].transpose() * r;
      for (std::size_t j = 0; j < term.blocks.size(); ++j) {
        const int oj = index[term.blocks[j]];
        H.block(oi, oj, kNodeTangent, kNodeTangent) += Jt[i].transpose() * Jt[j];
      }
    }
  }
  const int nk = n - nm;
  Eigen::MatrixXd Hs = H.bottomRightCorner(nk, nk);
  Eigen::VectorXd gs = g.tail(nk);
  if (nm > 0) {
    const Eigen::MatrixXd Hmm_inv = pseudoInverse(H.topLeftCorner(nm, nm));
    const Eigen::MatrixXd Hkm = H.bottomLeftCorner(nk, nm);
    Hs -= Hkm * Hmm_inv * Hkm.transpose();
    gs -= Hkm * Hmm_inv * g.head(nm);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Hs + Hs.transpose()));
  if (es.info() != Eigen::Success) return fail("eigen decomposition of the prior failed");
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double floor = kMarginalEigenFloor * std::max(ev.maxCoeff(), 0.0);
  std::vector<int> keep_cols;
  for (int i = 0; i < ev.size(); ++i) {
    if (ev[i] > floor && ev[i] > 0.0) keep_cols.push_back(i);
  }
  if (keep_cols.empty()) return fail("the kept nodes get no information");
  const int m = static_cast<int>(keep_cols.size());
  Eigen::MatrixXd J0(m, nk);
  Eigen::VectorXd r0(m);
  for (int row = 0; row < m; ++row) {
    const int c = keep_cols[row];
    const double s = std::sqrt(ev[c]);
    J0.row(row) = s * es.eigenvectors().col(c).transpose();
    r0[row] = es.eigenvectors().col(c).dot(gs) / s;
  }
  std::vector<NodeBlock> x0(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    std::copy(kept[k], kept[k] + kNodeSize, x0[k].begin());
  }
  return std::make_unique<MarginalizationPrior>(std::move(J0), std::move(r0), std::move(x0));
}

}  // namespace core
}  // namespace dynamic_fusion_slam
