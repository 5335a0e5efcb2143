/**
 * @file quantile.h
 * @brief The tests' and benchmarks' name for the project's one quantile, core::eval::quantile
 *        (linear between the order statistics; see core/eval/quantile.h).
 */
#pragma once

#include "dynamic_fusion_slam/core/eval/quantile.h"

#include <utility>
#include <vector>

namespace dfs_test {

/// The @p q quantile (0..1) of @p v; NaN when @p v is empty.
inline double quantile(std::vector<double> v, double q) {
  return dynamic_fusion_slam::core::eval::quantile(std::move(v), q);
}

}  // namespace dfs_test
