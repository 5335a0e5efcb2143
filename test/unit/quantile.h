/**
 * @file quantile.h
 * @brief The one quantile the tests and benchmarks print and assert on.
 */
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace dfs_test {

/// The @p q quantile (0..1) of @p v, linearly interpolated between the order statistics
/// (q = 0.5 of an even count: the mean of the two middle values; q = 1: the maximum).
/// NaN when @p v is empty.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = std::min(std::max(q, 0.0), 1.0) * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

}  // namespace dfs_test
