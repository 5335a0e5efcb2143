#include "dynamic_fusion_slam/core/fusion/degeneracy_inflation.h"

#include <algorithm>
#include <cmath>

namespace dynamic_fusion_slam {
namespace core {

Mat6 inflateDegenerateDirection(const Mat6& cov, const QualityFigures& q, double threshold,
                                double sigma) {
  const double n = q.degenerate_direction.norm();
  if (!std::isfinite(q.degeneracy) || !std::isfinite(n) || n < 1e-9 || !std::isfinite(sigma) ||
      !std::isfinite(threshold) || threshold >= 1.0 || q.degeneracy <= threshold) {
    return cov;
  }
  const double f = std::min(1.0, (q.degeneracy - threshold) / (1.0 - threshold));
  const Vec3 d = q.degenerate_direction / n;
  Mat6 out = cov;
  out.topLeftCorner<3, 3>() += sigma * sigma * f * d * d.transpose();
  return out;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
