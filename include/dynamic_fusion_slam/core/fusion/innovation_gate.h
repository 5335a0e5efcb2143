/**
 * @file innovation_gate.h
 * @brief Innovation gate with an adaptive width (the paper's Eq. 3).
 *
 * A measurement with innovation nu = z - h(x) (any dimension, e.g. the 6-vector of a pose
 * residual in the tangent space, units of the measurement) and innovation covariance Sigma
 * (= H P H^T + R, same units squared) is rejected when
 *
 *     ||nu|| > gamma * sqrt(tr Sigma),    i.e. the ratio r = ||nu|| / sqrt(tr Sigma) > gamma.
 *
 * For a consistent sensor E[||nu||^2] = tr Sigma, so E[r^2] = 1 whatever the dimension.
 *
 * Adaptation ("recent variability of the environment"): the gate keeps the ratios r of its
 * last `window` accepted measurements and their root mean square s = sqrt(mean r^2) (1 for
 * honest covariances, larger when the environment makes the innovations vary more than the
 * covariances say). The width used is gamma_t = clamp(gamma * s, gamma_min, gamma_max); with
 * fewer than kMinAdaptSamples ratios s = 1 (gamma_t = clamp(gamma)). Only accepted ratios
 * enter, so rejected outliers cannot widen the gate for themselves. With adapt off the width
 * is gamma as given. One gate per sensor.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"

#include <Eigen/Core>

#include <deque>
#include <string>

namespace dynamic_fusion_slam {
namespace core {

/// Ratios needed before the width adapts.
constexpr int kMinAdaptSamples = 3;

/// Options of InnovationGate (the gate tab of cfg/Fusion.cfg; window = complexity_window).
struct GateOptions {
  bool enabled = true;
  double gamma = 3.0;
  bool adapt = true;
  double gamma_min = 2.0;
  double gamma_max = 6.0;
  int window = 20;  ///< accepted ratios in the running spread

  static GateOptions from(const AdaptiveFusionOptions& o);
  std::string validate() const;  ///< empty when valid
};

/// Outcome of one gate test.
struct GateResult {
  bool accept = false;   ///< false also for invalid input
  bool valid = false;    ///< false: non-finite nu, sizes differ, tr Sigma <= 0 or non-finite
  double ratio = 0.0;    ///< r = ||nu|| / sqrt(tr Sigma) (inf when invalid)
  double gamma = 0.0;    ///< the width used
};

/// The fixed gate: r against @p gamma (no state). Invalid input is rejected.
GateResult gateInnovation(const Eigen::VectorXd& nu, const Eigen::MatrixXd& sigma, double gamma);

/// d^2 = nu^T Sigma^-1 nu (via LDLT); NaN when the sizes differ, anything is non-finite or
/// Sigma is not positive definite.
double mahalanobisSquared(const Eigen::VectorXd& nu, const Eigen::MatrixXd& sigma);

/// Stateful per-sensor gate with the adaptive width.
class InnovationGate {
 public:
  explicit InnovationGate(const GateOptions& options = GateOptions());

  /// Tests one innovation. Disabled: always accepts valid input (ratio still computed).
  GateResult test(const Eigen::VectorXd& nu, const Eigen::MatrixXd& sigma);

  /// The width the next test will use.
  double currentGamma() const;
  /// s = sqrt(mean r^2) over the accepted window (1 before kMinAdaptSamples).
  double spread() const;
  void reset() { ratios_.clear(); }
  const GateOptions& options() const { return options_; }
  void setOptions(const GateOptions& o) { options_ = o; }

 private:
  GateOptions options_;
  std::deque<double> ratios_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
