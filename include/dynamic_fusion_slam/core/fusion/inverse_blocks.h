/**
 * @file inverse_blocks.h
 * @brief The diagonal blocks of the inverse of a symmetric positive-definite matrix: the
 * marginal covariances of a graph's nodes from its information matrix H = J^T W J.
 *
 * With the Cholesky factor H = L L^T and M = L^-1 (lower triangular), H^-1 = M^T M, and the
 * diagonal block k (rows and columns c .. c + b of a block size b) is M_k^T M_k over the
 * column block k of M, whose rows above c are zero. That column block solves
 * L[c:, c:] X = the first b columns of the identity, a triangular solve of n - c rows only:
 * about n^3 / 6 multiply-adds for all blocks instead of n^3 / 2 for the whole inverse (the
 * sliding window's H is 150 x 150, solved after every measurement).
 */
#pragma once

#include <Eigen/Core>

#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// The n / block diagonal blocks of H^-1, in order. Only the lower triangle of @p H is read.
/// False (and @p blocks cleared) when n is not a multiple of @p block, H is not positive
/// definite or anything is non-finite.
bool diagonalBlocksOfInverse(const Eigen::MatrixXd& H, int block,
                             std::vector<Eigen::MatrixXd>* blocks);

/// Adds J^T J of a row-compressed sparse J (row pointers, column indices, values; ceres's
/// CRSMatrix layout) to the lower triangle of the n x n @p H (the upper triangle is left as is).
/// Consecutive rows with the same columns are taken as one dense block (a rank update); entries
/// with a column outside [0, n) are skipped.
void addNormalLower(const std::vector<int>& rows, const std::vector<int>& cols,
                    const std::vector<double>& values, Eigen::MatrixXd* H);

}  // namespace core
}  // namespace dynamic_fusion_slam
