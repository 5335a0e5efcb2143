#include "dynamic_fusion_slam/core/fusion/innovation_gate.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {

GateOptions GateOptions::from(const AdaptiveFusionOptions& o) {
  GateOptions g;
  g.enabled = o.enable_innovation_gate;
  g.gamma = o.gamma;
  g.adapt = o.adapt_gamma;
  g.gamma_min = o.gamma_min;
  g.gamma_max = o.gamma_max;
  g.window = o.complexity_window;
  return g;
}

std::string GateOptions::validate() const {
  std::ostringstream why;
  if (!std::isfinite(gamma) || gamma <= 0.0) why << "gamma must be > 0; ";
  if (!std::isfinite(gamma_min) || gamma_min <= 0.0) why << "gamma_min must be > 0; ";
  if (!std::isfinite(gamma_max) || gamma_max < gamma_min) why << "gamma_max must be >= gamma_min; ";
  if (window < 1) why << "window must be >= 1; ";
  return why.str();
}

GateResult gateInnovation(const Eigen::VectorXd& nu, const Eigen::MatrixXd& sigma, double gamma) {
  GateResult r;
  r.gamma = gamma;
  r.ratio = std::numeric_limits<double>::infinity();
  if (nu.size() == 0 || sigma.rows() != nu.size() || sigma.cols() != nu.size() ||
      !nu.allFinite() || !sigma.allFinite()) {
    return r;
  }
  const double tr = sigma.trace();
  if (!(tr > 0.0) || !std::isfinite(gamma)) return r;
  r.valid = true;
  r.ratio = nu.norm() / std::sqrt(tr);
  r.accept = r.ratio <= gamma;
  return r;
}

double mahalanobisSquared(const Eigen::VectorXd& nu, const Eigen::MatrixXd& sigma) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (nu.size() == 0 || sigma.rows() != nu.size() || sigma.cols() != nu.size() ||
      !nu.allFinite() || !sigma.allFinite()) {
    return nan;
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(sigma);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return nan;
  const Eigen::VectorXd d = ldlt.vectorD();
  if (d.minCoeff() <= 0.0) return nan;
  const double m = nu.dot(ldlt.solve(nu));
  return std::isfinite(m) && m >= 0.0 ? m : nan;
}

InnovationGate::InnovationGate(const GateOptions& options) : options_(options) {}

double InnovationGate::spread() const {
  if (static_cast<int>(ratios_.size()) < kMinAdaptSamples) return 1.0;
  double sum = 0.0;
  for (double r : ratios_) sum += r * r;
  return std::sqrt(sum / static_cast<double>(ratios_.size()));
}

double InnovationGate::currentGamma() const {
  const double s = options_.adapt ? spread() : 1.0;
  const double g = options_.gamma * s;
  if (!options_.adapt) return g;
  return std::min(std::max(g, options_.gamma_min), std::max(options_.gamma_max, options_.gamma_min));
}

GateResult InnovationGate::test(const Eigen::VectorXd& nu, const Eigen::MatrixXd& sigma) {
  GateResult r = gateInnovation(nu, sigma, currentGamma());
  if (!r.valid) return r;
  if (!options_.enabled) r.accept = true;
  if (r.accept) {
    ratios_.push_back(r.ratio);
    while (static_cast<int>(ratios_.size()) > std::max(options_.window, 1)) ratios_.pop_front();
  }
  return r;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
