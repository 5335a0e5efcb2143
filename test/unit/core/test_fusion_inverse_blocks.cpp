// The marginal covariances of the window's nodes: diagonal blocks of H^-1 and H = J^T J.
#include "dynamic_fusion_slam/core/fusion/inverse_blocks.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace dynamic_fusion_slam::core;

namespace {
Eigen::MatrixXd randomSpd(int n, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = g(*rng);
  // Badly scaled like a pose graph's H (metres, radians, biases): scales 1e-2 .. 1e4.
  Eigen::VectorXd s(n);
  for (int i = 0; i < n; ++i) s(i) = std::pow(10.0, -2.0 + 6.0 * (i % 5) / 4.0);
  const Eigen::MatrixXd spd = A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  return s.asDiagonal() * spd * s.asDiagonal();
}
}  // namespace

TEST(FusionInverseBlocks, MatchTheFullInverse) {
  std::mt19937 rng(7);
  for (int nodes : {1, 2, 4, 10}) {
    const int b = 15, n = nodes * b;
    const Eigen::MatrixXd H = randomSpd(n, &rng);
    const Eigen::MatrixXd C = H.inverse();
    Eigen::MatrixXd only_lower = H;
    only_lower.triangularView<Eigen::StrictlyUpper>().setConstant(12345.0);  // never read
    std::vector<Eigen::MatrixXd> blocks;
    ASSERT_TRUE(diagonalBlocksOfInverse(only_lower, b, &blocks));
    ASSERT_EQ(static_cast<int>(blocks.size()), nodes);
    for (int k = 0; k < nodes; ++k) {
      const Eigen::MatrixXd ref = C.block(k * b, k * b, b, b);
      EXPECT_LT((blocks[k] - ref).norm(), 1e-9 * ref.norm()) << "nodes " << nodes << " block " << k;
      EXPECT_LT((blocks[k] - blocks[k].transpose()).norm(), 1e-12 * ref.norm());
    }
  }
}

TEST(FusionInverseBlocks, BadInputRefused) {
  std::mt19937 rng(3);
  std::vector<Eigen::MatrixXd> blocks{Eigen::MatrixXd::Identity(2, 2)};
  const Eigen::MatrixXd H = randomSpd(30, &rng);
  EXPECT_FALSE(diagonalBlocksOfInverse(H, 7, &blocks));  // 30 is not a multiple of 7
  EXPECT_TRUE(blocks.empty());
  EXPECT_FALSE(diagonalBlocksOfInverse(H, 0, &blocks));
  EXPECT_FALSE(diagonalBlocksOfInverse(Eigen::MatrixXd(), 15, &blocks));
  Eigen::MatrixXd singular = H;
  singular.row(3).setZero();
  singular.col(3).setZero();
  EXPECT_FALSE(diagonalBlocksOfInverse(singular, 15, &blocks));
  Eigen::MatrixXd indefinite = H;
  indefinite(20, 20) = -1.0;
  EXPECT_FALSE(diagonalBlocksOfInverse(indefinite, 15, &blocks));
  Eigen::MatrixXd nan = H;
  nan(25, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(diagonalBlocksOfInverse(nan, 15, &blocks));
  EXPECT_TRUE(blocks.empty());
}

TEST(FusionInverseBlocks, NormalMatrixFromRowCompressedJacobian) {
  // J (4 x 5) with rows of different sparsity, columns unsorted in one row.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(4, 5);
  J(0, 0) = 1.0; J(0, 3) = -2.0;
  J(1, 4) = 0.5; J(1, 1) = 3.0; J(1, 2) = -1.5;  // stored in this (unsorted) order
  J(3, 2) = 4.0;                                  // row 2 is empty
  std::vector<int> rows{0, 2, 5, 5, 6};
  std::vector<int> cols{0, 3, 4, 1, 2, 2};
  std::vector<double> values{1.0, -2.0, 0.5, 3.0, -1.5, 4.0};
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(5, 5);
  addNormalLower(rows, cols, values, &H);
  const Eigen::MatrixXd ref = J.transpose() * J;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      if (i >= j) EXPECT_DOUBLE_EQ(H(i, j), ref(i, j)) << i << "," << j;
      else EXPECT_DOUBLE_EQ(H(i, j), 0.0) << i << "," << j;
    }
  }
}

TEST(FusionInverseBlocks, NormalMatrixOfRowGroupsMatchesDense) {
  // Rows in groups with a shared column pattern (as ceres writes a residual block), one dense
  // group over every column (a marginalisation prior), single rows, unsorted patterns.
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = 45;
  std::vector<int> rows{0}, cols;
  std::vector<double> values;
  std::vector<std::vector<int>> patterns;
  patterns.push_back({});
  for (int c = 0; c < n; ++c) patterns.back().push_back(c);           // dense
  patterns.push_back({15, 16, 17, 30, 31, 32});                       // two blocks
  patterns.push_back({40, 2, 7});                                     // unsorted
  patterns.push_back({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14});
  std::vector<int> group_rows{15, 6, 1, 4};
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(30, n);
  int r = 0;
  for (std::size_t p = 0; p < patterns.size(); ++p) {
    for (int k = 0; k < group_rows[p]; ++k, ++r) {
      for (int c : patterns[p]) {
        const double v = g(rng);
        J(r, c) = v;
        cols.push_back(c);
        values.push_back(v);
      }
      rows.push_back(static_cast<int>(cols.size()));
    }
  }
  J.conservativeResize(r, n);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  addNormalLower(rows, cols, values, &H);
  const Eigen::MatrixXd ref = J.transpose() * J;
  const Eigen::MatrixXd lower = ref.triangularView<Eigen::Lower>();
  EXPECT_LT((H - lower).norm(), 1e-12 * ref.norm());
}
