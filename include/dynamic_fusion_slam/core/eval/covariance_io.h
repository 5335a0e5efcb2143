/**
 * @file covariance_io.h
 * @brief The position-covariance side file of an estimated trajectory (`<traj>.cov`).
 *
 * One line per pose: `t c00 c01 c02 c10 c11 c12 c20 c21 c22`, the stamp [s] of the estimate
 * it belongs to and the 3x3 covariance [m^2] of the position in the estimate's world frame,
 * row-major. `#` comments and blank lines are ignored. Lines with a wrong field count, text,
 * NaN/Inf or an asymmetric matrix (|c_ij - c_ji| > 1e-9 * (1 + max|c|)) are skipped and
 * counted. The matrix is symmetrised; positive definiteness is checked where it is used.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// A stamped 3x3 position covariance [m^2], world frame of the estimate.
struct StampedCovariance {
  double t = 0.0;
  Mat3 covariance = Mat3::Identity();
};

/// Outcome of readCovariances().
struct CovarianceReadResult {
  bool ok = false;
  std::string error;
  std::vector<StampedCovariance> covariances;  ///< sorted by stamp when ok
  std::size_t lines_total = 0;
  std::size_t skipped_malformed = 0;
  std::size_t skipped_nonfinite = 0;
  std::vector<std::string> problems;           ///< first few "line N: reason"
};

/// Parse a covariance side file from a stream; no valid line is an error. Unsorted input is sorted.
CovarianceReadResult readCovariances(std::istream& in);

/// Parse a covariance side file; a file that cannot be opened is an error naming the path.
CovarianceReadResult readCovariancesFile(const std::string& path);

/// Write covariances in the side-file format (round-trip precision).
void writeCovariances(std::ostream& out, const std::vector<StampedCovariance>& covariances);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
