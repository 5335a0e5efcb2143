#include "dynamic_fusion_slam/core/fusion/inverse_blocks.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cstddef>

namespace dynamic_fusion_slam {
namespace core {

bool diagonalBlocksOfInverse(const Eigen::MatrixXd& H, int block,
                             std::vector<Eigen::MatrixXd>* blocks) {
  blocks->clear();
  const int n = static_cast<int>(H.rows());
  if (block < 1 || n == 0 || H.cols() != n || n % block != 0) return false;
  const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(H);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::MatrixXd& factor = llt.matrixLLT();  // L in the lower triangle
  blocks->reserve(static_cast<std::size_t>(n / block));
  for (int c = 0; c < n; c += block) {
    const int m = n - c;
    Eigen::MatrixXd X = Eigen::MatrixXd::Identity(m, block);
    factor.bottomRightCorner(m, m).triangularView<Eigen::Lower>().solveInPlace(X);
    if (!X.allFinite()) {  // also a NaN in H: the factorisation carries it into X
      blocks->clear();
      return false;
    }
    blocks->push_back(X.transpose() * X);
  }
  return true;
}

void addNormalLower(const std::vector<int>& rows, const std::vector<int>& cols,
                    const std::vector<double>& values, Eigen::MatrixXd* H) {
  using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int n = static_cast<int>(H->rows());
  const std::size_t num_rows = rows.empty() ? 0 : rows.size() - 1;
  std::size_t r0 = 0;
  while (r0 < num_rows) {
    // Consecutive rows with the same columns (a residual block's rows, a dense prior's) are
    // one row-major block of values: J_g^T J_g with Eigen's rank update, then scattered.
    const int b0 = rows[r0];
    const int m = rows[r0 + 1] - b0;
    std::size_t r1 = r0 + 1;
    while (r1 < num_rows && rows[r1 + 1] - rows[r1] == m &&
           std::equal(cols.begin() + rows[r1], cols.begin() + rows[r1 + 1], cols.begin() + b0)) {
      ++r1;
    }
    if (m > 0) {
      const Eigen::Map<const RowBlock> J(values.data() + b0, static_cast<Eigen::Index>(r1 - r0), m);
      Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m, m);
      G.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
      for (int j = 0; j < m; ++j) {
        const int cj = cols[static_cast<std::size_t>(b0 + j)];
        if (cj < 0 || cj >= n) continue;
        for (int i = j; i < m; ++i) {
          const int ci = cols[static_cast<std::size_t>(b0 + i)];
          if (ci < 0 || ci >= n) continue;
          if (ci >= cj) (*H)(ci, cj) += G(i, j);
          else (*H)(cj, ci) += G(i, j);
        }
      }
    }
    r0 = r1;
  }
}

}  // namespace core
}  // namespace dynamic_fusion_slam
