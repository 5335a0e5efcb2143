#include "dynamic_fusion_slam/core/fusion/mutual_information.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace {
constexpr double kMaxAbsRho = 1.0 - 1e-9;

/// -0.5 log(1 - rho^2) with |rho| bounded.
double informationOf(double rho) {
  const double r = std::min(std::abs(rho), kMaxAbsRho);
  return -0.5 * std::log(1.0 - r * r);
}
}  // namespace

MutualInformationOptions MutualInformationOptions::from(const AdaptiveFusionOptions& o) {
  MutualInformationOptions m;
  m.enabled = o.enable_mutual_information;
  m.tau = o.tau;
  m.window = o.mi_window;
  m.penalty = o.mi_penalty;
  m.min_pairs = std::min(5, o.mi_window);
  m.significance_z = o.mi_significance_z;
  return m;
}

std::string MutualInformationOptions::validate() const {
  std::ostringstream why;
  if (!std::isfinite(tau) || tau < 0.0) why << "tau must be >= 0; ";
  if (window < 3) why << "window must be >= 3; ";
  if (!std::isfinite(penalty) || penalty < 0.0) why << "penalty must be >= 0; ";
  if (min_pairs < 3) why << "min_pairs must be >= 3; ";
  if (min_pairs > window) why << "min_pairs > window; ";
  if (!std::isfinite(significance_z) || significance_z < 0.0) why << "significance_z must be >= 0; ";
  return why.str();
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  double sa = 0.0, sb = 0.0;
  int m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(a[i]) && std::isfinite(b[i])) {
      sa += a[i];
      sb += b[i];
      ++m;
    }
  }
  if (m < 2) return std::numeric_limits<double>::quiet_NaN();
  const double ma = sa / m, mb = sb / m;
  double cab = 0.0, caa = 0.0, cbb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(a[i]) && std::isfinite(b[i])) {
      const double da = a[i] - ma, db = b[i] - mb;
      cab += da * db;
      caa += da * da;
      cbb += db * db;
    }
  }
  if (!(caa > 0.0) || !(cbb > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return cab / std::sqrt(caa * cbb);
}

double gaussianMutualInformation(const std::vector<double>& a, const std::vector<double>& b) {
  int m = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (std::isfinite(a[i]) && std::isfinite(b[i])) ++m;
  }
  if (m < 3) return 0.0;
  const double rho = correlation(a, b);
  return std::isfinite(rho) ? informationOf(rho) : 0.0;
}

Eigen::VectorXd predictionShare(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Sigma) {
  const Eigen::Index n = P.rows();
  if (n == 0 || P.cols() != n || Sigma.rows() != n || Sigma.cols() != n) return Eigen::VectorXd();
  Eigen::VectorXd f(n);
  for (Eigen::Index c = 0; c < n; ++c) {
    const double p = P(c, c), s = Sigma(c, c);
    if (!std::isfinite(p) || !std::isfinite(s) || !(s > 0.0)) return Eigen::VectorXd();
    f[c] = std::min(std::max(p / s, 0.0), 1.0);
  }
  return f;
}

MutualInformation::MutualInformation(const MutualInformationOptions& options) : options_(options) {}

void MutualInformation::addStep(const std::map<std::string, Eigen::VectorXd>& innovations) {
  std::map<std::string, InnovationSample> samples;
  for (const auto& kv : innovations) samples[kv.first].innovation = kv.second;
  addStep(samples);
}

void MutualInformation::addStep(const std::map<std::string, InnovationSample>& samples) {
  std::map<std::string, InnovationSample> step;
  for (const auto& kv : samples) {
    const Eigen::VectorXd& v = kv.second.innovation;
    if (v.size() == 0 || !v.allFinite()) continue;
    if (dim_ < 0) dim_ = static_cast<int>(v.size());
    if (v.size() != dim_) continue;
    InnovationSample kept;
    kept.innovation = v;
    const Eigen::VectorXd& f = kv.second.prediction_share;
    if (f.size() == dim_ && f.allFinite() && f.minCoeff() >= 0.0 && f.maxCoeff() <= 1.0) {
      kept.prediction_share = f;
    }
    step.emplace(kv.first, std::move(kept));
  }
  steps_.push_back(std::move(step));
  while (static_cast<int>(steps_.size()) > std::max(options_.window, 1)) steps_.pop_front();
}

bool MutualInformation::expectedCorrelation(const std::string& a, const std::string& b,
                                            Eigen::VectorXd* rho, int* n) const {
  if (a == b || dim_ <= 0) return false;
  *rho = Eigen::VectorXd::Zero(dim_);
  *n = 0;
  for (const auto& s : steps_) {
    const auto ia = s.find(a), ib = s.find(b);
    if (ia == s.end() || ib == s.end()) continue;
    const Eigen::VectorXd& fa = ia->second.prediction_share;
    const Eigen::VectorXd& fb = ib->second.prediction_share;
    if (fa.size() != dim_ || fb.size() != dim_) return false;
    *rho += fa.cwiseProduct(fb).cwiseSqrt();
    ++*n;
  }
  if (*n < std::max(options_.min_pairs, 3)) return false;
  *rho /= *n;
  return true;
}

bool MutualInformation::pairExpectation(const std::string& a, const std::string& b,
                                        double* expected, double* lower) const {
  Eigen::VectorXd rho;
  int n = 0;
  if (!expectedCorrelation(a, b, &rho, &n)) return false;
  // Fisher: atanh(rho_hat) ~ N(atanh(rho), 1 / (n - 3)).
  const double margin = std::max(options_.significance_z, 0.0) / std::sqrt(std::max(n - 3, 1));
  double e = 0.0, l = 0.0;
  for (int c = 0; c < dim_; ++c) {
    e += informationOf(rho[c]);
    const double z = std::atanh(std::min(rho[c], kMaxAbsRho)) - margin;
    l += z > 0.0 ? informationOf(std::tanh(z)) : 0.0;
  }
  *expected = e / dim_;
  *lower = l / dim_;
  return true;
}

double MutualInformation::expectedPairInformation(const std::string& a, const std::string& b) const {
  double e = 0.0, l = 0.0;
  return pairExpectation(a, b, &e, &l) ? e : std::numeric_limits<double>::quiet_NaN();
}

double MutualInformation::lowerPairInformation(const std::string& a, const std::string& b) const {
  double e = 0.0, l = 0.0;
  return pairExpectation(a, b, &e, &l) ? l : std::numeric_limits<double>::quiet_NaN();
}

int MutualInformation::pairedSamples(const std::string& a, const std::string& b) const {
  int n = 0;
  for (const auto& s : steps_) {
    if (s.count(a) && s.count(b)) ++n;
  }
  return n;
}

double MutualInformation::pairInformation(const std::string& a, const std::string& b) const {
  if (a == b || dim_ <= 0) return 0.0;
  std::vector<std::vector<double>> xa(dim_), xb(dim_);
  for (const auto& s : steps_) {
    const auto ia = s.find(a), ib = s.find(b);
    if (ia == s.end() || ib == s.end()) continue;
    for (int c = 0; c < dim_; ++c) {
      xa[c].push_back(ia->second.innovation[c]);
      xb[c].push_back(ib->second.innovation[c]);
    }
  }
  if (static_cast<int>(xa[0].size()) < std::max(options_.min_pairs, 3)) return 0.0;
  double sum = 0.0;
  int used = 0;
  for (int c = 0; c < dim_; ++c) {
    if (!std::isfinite(correlation(xa[c], xb[c]))) continue;  // constant component
    sum += gaussianMutualInformation(xa[c], xb[c]);
    ++used;
  }
  return used > 0 ? sum / used : 0.0;
}

SensorInformation MutualInformation::sensor(const std::string& a) const {
  std::set<std::string> others;
  for (const auto& s : steps_) {
    for (const auto& kv : s) {
      if (kv.first != a) others.insert(kv.first);
    }
  }
  SensorInformation out;
  double sum = 0.0, expected = 0.0, lower = 0.0;
  for (const auto& b : others) {
    if (pairedSamples(a, b) < std::max(options_.min_pairs, 3)) continue;
    sum += pairInformation(a, b);
    double e = 0.0, l = 0.0;
    if (pairExpectation(a, b, &e, &l)) {
      expected += e;
      lower += l;
    } else {
      expected = std::numeric_limits<double>::quiet_NaN();  // one pair unknown: E_a unknown
    }
    ++out.pairs;
  }
  if (out.pairs > 0) {
    out.information = sum / out.pairs;
    if (std::isfinite(expected)) {
      out.expected = expected / out.pairs;
      out.lower = lower / out.pairs;
    }
    const bool below_tau = out.information < options_.tau;
    const bool below_health = !std::isfinite(out.lower) || out.information < out.lower;
    if (options_.enabled && below_tau && below_health) out.penalty = options_.penalty;
  }
  return out;
}

std::map<std::string, SensorInformation> MutualInformation::evaluate() const {
  std::set<std::string> ids;
  for (const auto& s : steps_) {
    for (const auto& kv : s) ids.insert(kv.first);
  }
  std::map<std::string, SensorInformation> out;
  for (const auto& id : ids) out[id] = sensor(id);
  return out;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
