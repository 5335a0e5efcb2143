#include "dynamic_fusion_slam/core/eval/quantile.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

double quantileOfSorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty() || std::isnan(q)) return std::numeric_limits<double>::quiet_NaN();
  const double pos = std::min(std::max(q, 0.0), 1.0) * static_cast<double>(sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const std::size_t j = std::min(i + 1, sorted.size() - 1);
  return sorted[i] + (pos - static_cast<double>(i)) * (sorted[j] - sorted[i]);
}

double quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return quantileOfSorted(values, q);
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
