/**
 * @file quantile.h
 * @brief The one quantile every figure of the project is printed with: error medians (ate.h),
 *        latency medians and p99 (pipeline.h), and the tests' and benchmarks' percentiles.
 *
 * For n values sorted as v_0 <= ... <= v_{n-1} and q in [0, 1]: the position p = q (n - 1),
 * i = floor(p), and the quantile v_i + (p - i) (v_{i+1} - v_i), linear between neighbouring
 * order statistics (type 7 of Hyndman and Fan, numpy's default). q = 0.5 of an even count is
 * the mean of the two middle values; q = 0 the minimum, q = 1 the maximum.
 */
#pragma once

#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// The @p q quantile of @p sorted, which must be sorted ascending; q is clamped to [0, 1].
/// NaN when @p sorted is empty or q is NaN.
double quantileOfSorted(const std::vector<double>& sorted, double q);

/// The @p q quantile of @p values in any order (sorts a copy). NaN when empty.
double quantile(std::vector<double> values, double q);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
