/**
 * @file robust_loss.h
 * @brief The adaptive robust loss of the paper's Eq. 4 as a ceres::LossFunction.
 *
 * Eq. 4 reads rho(xi) = xi^2 / (1 + lambda |xi|). Here xi is the *norm of the whitened residual
 * block* (the residual multiplied by its square-root information, so xi is in standard
 * deviations and lambda in 1/standard deviation). Ceres hands a LossFunction the squared norm
 * s = xi^2 (and minimises 1/2 sum rho(s)), so with u = sqrt(s):
 *
 *     rho(s)   = s / (1 + lambda u)
 *     rho'(s)  = (1 + lambda u / 2) / (1 + lambda u)^2                      (> 0, = 1 at s = 0)
 *     rho''(s) = -lambda (3 + lambda u) / (4 u (1 + lambda u)^3)            (< 0 for lambda > 0)
 *
 * rho is quadratic near 0 and grows like xi / lambda for large residuals (an L1 tail, like
 * soft-L1 or Huber), so an outlier's pull is bounded. lambda = 0 is the plain quadratic
 * (rho = s, rho' = 1, rho'' = 0). rho'' is unbounded as s -> 0 (like -3 lambda / (4 sqrt(s)));
 * it is evaluated at max(s, kRobustSecondDerivativeFloor) so it stays finite. Ceres' corrector
 * uses only sqrt(rho') when rho'' <= 0, so this floor never changes a step.
 *
 * Combined with a reliability weight w: `new ceres::ScaledLoss(new AdaptiveRobustLoss(l), w,
 * ceres::TAKE_OWNERSHIP)` gives w * rho(s).
 */
#pragma once

#include <ceres/loss_function.h>

namespace dynamic_fusion_slam {
namespace core {

/// s below which rho''(s) is evaluated at this floor [squared standard deviations].
constexpr double kRobustSecondDerivativeFloor = 1e-16;

/// rho(xi) = xi^2 / (1 + lambda |xi|) of Eq. 4 in terms of the residual norm xi itself.
double robustRhoOfNorm(double xi, double lambda);

/// rho(s), rho'(s), rho''(s) of the file comment for a squared norm s >= 0 (negative or NaN s
/// is treated as 0; negative or NaN lambda as 0).
void evaluateRobustLoss(double s, double lambda, double rho[3]);

/**
 * The Ceres loss. lambda may be changed between solves with setLambda() (not during one: Ceres
 * evaluates from its threads). Not adaptive on its own: the estimator sets lambda.
 */
class AdaptiveRobustLoss : public ceres::LossFunction {
 public:
  explicit AdaptiveRobustLoss(double lambda) : lambda_(lambda) {}
  void Evaluate(double s, double rho[3]) const override { evaluateRobustLoss(s, lambda_, rho); }
  double lambda() const { return lambda_; }
  void setLambda(double lambda) { lambda_ = lambda; }

 private:
  double lambda_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
