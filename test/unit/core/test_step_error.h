// Shared by the front-ends' simulator consistency tests: a measured step against the true
// motion, and the median of a sample.
#pragma once

#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/types.h"

#include "quantile.h"

#include <vector>

namespace dynamic_fusion_slam {
namespace test {

/// Error of the measured motion @p Z against the true one: (translation, rotation vector) of
/// Z^-1 * truth, in the measurement's frame.
inline core::Vec6 stepError(const core::Pose3& Z, const core::Pose3& truth) {
  const core::Pose3 E = Z.inverse() * truth;
  core::Vec6 e;
  e.head<3>() = E.translation();
  e.tail<3>() = core::logSO3(E.linear());
  return e;
}

/// Median (dfs_test::quantile at 0.5: the mean of the middle two of an even count; NaN when
/// empty).
inline double median(const std::vector<double>& v) { return dfs_test::quantile(v, 0.5); }

}  // namespace test
}  // namespace dynamic_fusion_slam
