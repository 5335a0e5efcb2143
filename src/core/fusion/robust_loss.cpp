#include "dynamic_fusion_slam/core/fusion/robust_loss.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {

double robustRhoOfNorm(double xi, double lambda) {
  if (!std::isfinite(lambda) || lambda < 0.0) lambda = 0.0;
  const double a = std::abs(xi);
  return a * a / (1.0 + lambda * a);
}

void evaluateRobustLoss(double s, double lambda, double rho[3]) {
  if (!(s > 0.0)) s = 0.0;  // also NaN
  if (!std::isfinite(lambda) || lambda < 0.0) lambda = 0.0;
  if (lambda == 0.0) {
    rho[0] = s;
    rho[1] = 1.0;
    rho[2] = 0.0;
    return;
  }
  if (std::isinf(s)) {
    rho[0] = s;
    rho[1] = 0.0;
    rho[2] = 0.0;
    return;
  }
  const double u = std::sqrt(s);
  const double d = 1.0 + lambda * u;
  rho[0] = s / d;
  rho[1] = (1.0 + 0.5 * lambda * u) / (d * d);
  const double uf = std::sqrt(std::max(s, kRobustSecondDerivativeFloor));
  const double df = 1.0 + lambda * uf;
  rho[2] = -lambda * (3.0 + lambda * uf) / (4.0 * uf * df * df * df);
}

}  // namespace core
}  // namespace dynamic_fusion_slam
