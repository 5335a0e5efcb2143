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
}  // namespace

MutualInformationOptions MutualInformationOptions::from(const AdaptiveFusionOptions& o) {
  MutualInformationOptions m;
  m.enabled = o.enable_mutual_information;
  m.tau = o.tau;
  m.window = o.mi_window;
  m.penalty = o.mi_penalty;
  m.min_pairs = std::min(5, o.mi_window);
  return m;
}

std::string MutualInformationOptions::validate() const {
  std::ostringstream why;
  if (!std::isfinite(tau) || tau < 0.0) why << "tau must be >= 0; ";
  if (window < 3) why << "window must be >= 3; ";
  if (!std::isfinite(penalty) || penalty < 0.0) why << "penalty must be >= 0; ";
  if (min_pairs < 3) why << "min_pairs must be >= 3; ";
  if (min_pairs > window) why << "min_pairs > window; ";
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
  if (!std::isfinite(rho)) return 0.0;
  const double r = std::min(std::abs(rho), kMaxAbsRho);
  return -0.5 * std::log(1.0 - r * r);
}

MutualInformation::MutualInformation(const MutualInformationOptions& options) : options_(options) {}

void MutualInformation::addStep(const std::map<std::string, Eigen::VectorXd>& innovations) {
  std::map<std::string, Eigen::VectorXd> step;
  for (const auto& kv : innovations) {
    const Eigen::VectorXd& v = kv.second;
    if (v.size() == 0 || !v.allFinite()) continue;
    if (dim_ < 0) dim_ = static_cast<int>(v.size());
    if (v.size() != dim_) continue;
    step.emplace(kv.first, v);
  }
  steps_.push_back(std::move(step));
  while (static_cast<int>(steps_.size()) > std::max(options_.window, 1)) steps_.pop_front();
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
      xa[c].push_back(ia->second[c]);
      xb[c].push_back(ib->second[c]);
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
  double sum = 0.0;
  for (const auto& b : others) {
    if (pairedSamples(a, b) < std::max(options_.min_pairs, 3)) continue;
    sum += pairInformation(a, b);
    ++out.pairs;
  }
  if (out.pairs > 0) {
    out.information = sum / out.pairs;
    if (options_.enabled && out.information < options_.tau) out.penalty = options_.penalty;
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
