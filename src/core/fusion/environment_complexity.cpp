#include "dynamic_fusion_slam/core/fusion/environment_complexity.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace {

bool avail(double v) { return std::isfinite(v) && v >= 0.0; }
double clamp01(double v) { return std::min(1.0, std::max(0.0, v)); }

}  // namespace

ComplexityOptions ComplexityOptions::from(const AdaptiveFusionOptions& o) {
  ComplexityOptions c;
  c.enabled = o.enable_complexity;
  c.kappa = o.kappa;
  c.c0 = o.c0;
  c.window = o.complexity_window;
  c.max_inflation = o.max_inflation;
  c.feature_reference = o.complexity_feature_reference;
  c.illumination_std_full = o.complexity_illumination_std;
  c.weight_feature = o.complexity_weight_feature;
  c.weight_motion = o.complexity_weight_motion;
  c.weight_illumination = o.complexity_weight_illumination;
  c.weight_geometry = o.complexity_weight_geometry;
  return c;
}

std::string ComplexityOptions::validate() const {
  std::ostringstream why;
  if (!std::isfinite(kappa) || kappa < 0.0) why << "kappa must be >= 0; ";
  if (!std::isfinite(c0) || c0 < 0.0 || c0 > 1.0) why << "c0 must be in [0, 1]; ";
  if (window < 1) why << "window must be >= 1; ";
  if (!std::isfinite(max_inflation) || max_inflation < 1.0) why << "max_inflation must be >= 1; ";
  if (!std::isfinite(feature_reference) || feature_reference <= 0.0) why << "feature_reference must be > 0; ";
  if (!std::isfinite(illumination_std_full) || illumination_std_full <= 0.0) {
    why << "illumination_std_full must be > 0; ";
  }
  const double w[4] = {weight_feature, weight_motion, weight_illumination, weight_geometry};
  double sum = 0.0;
  for (double v : w) {
    if (!std::isfinite(v) || v < 0.0) why << "cue weights must be >= 0; ";
    sum += v;
  }
  if (!(sum > 0.0)) why << "at least one cue weight must be > 0; ";
  return why.str();
}

double complexityBeta(double c, double kappa, double c0) {
  const double x = -kappa * (c - c0);
  if (x >= 0.0) {
    const double e = std::exp(-x);
    return e / (1.0 + e);
  }
  return 1.0 / (1.0 + std::exp(x));
}

EnvironmentComplexity::EnvironmentComplexity(const ComplexityOptions& options) : options_(options) {}

void EnvironmentComplexity::add(const QualityFigures& q) {
  Frame f;
  if (avail(q.coverage)) {
    f.feature = clamp01(1.0 - q.coverage);
  } else if (q.feature_count >= 0 && options_.feature_reference > 0.0) {
    f.feature = clamp01(1.0 - q.feature_count / options_.feature_reference);
  }
  if (avail(q.inlier_ratio)) {
    f.motion = clamp01(1.0 - q.inlier_ratio);
  } else if (q.tracked_count >= 0 && q.feature_count > 0) {
    f.motion = clamp01(1.0 - static_cast<double>(q.tracked_count) / q.feature_count);
  }
  if (avail(q.illumination_mean)) f.illumination_mean = q.illumination_mean;
  bool hessian = false;
  for (double e : q.hessian_eigenvalues) hessian = hessian || (std::isfinite(e) && e != 0.0);
  if (std::isfinite(q.degeneracy) && (hessian || q.degeneracy > 0.0)) {
    f.geometry = clamp01(q.degeneracy);
  }
  frames_.push_back(f);
  while (static_cast<int>(frames_.size()) > std::max(options_.window, 1)) frames_.pop_front();
}

ComplexityCues EnvironmentComplexity::evaluate() const {
  ComplexityCues out;
  double sf = 0, sm = 0, sg = 0, si = 0, si2 = 0;
  int nf = 0, nm = 0, ng = 0, ni = 0;
  for (const Frame& f : frames_) {
    if (f.feature >= 0.0) { sf += f.feature; ++nf; }
    if (f.motion >= 0.0) { sm += f.motion; ++nm; }
    if (f.geometry >= 0.0) { sg += f.geometry; ++ng; }
    if (f.illumination_mean >= 0.0) { si += f.illumination_mean; ++ni; }
  }
  if (nf > 0) out.feature = sf / nf;
  if (nm > 0) out.motion = sm / nm;
  if (ng > 0) out.geometry = sg / ng;
  if (ni >= 2) {
    const double mean = si / ni;
    for (const Frame& f : frames_) {
      if (f.illumination_mean >= 0.0) si2 += (f.illumination_mean - mean) * (f.illumination_mean - mean);
    }
    const double sd = std::sqrt(si2 / ni);  // population std over the window
    out.illumination = clamp01(sd / options_.illumination_std_full);
  }
  const double cue[4] = {out.feature, out.motion, out.illumination, out.geometry};
  const double w[4] = {options_.weight_feature, options_.weight_motion,
                       options_.weight_illumination, options_.weight_geometry};
  double num = 0.0, den = 0.0;
  for (int i = 0; i < 4; ++i) {
    if (cue[i] >= 0.0 && std::isfinite(w[i]) && w[i] > 0.0) {
      num += w[i] * cue[i];
      den += w[i];
    }
  }
  out.complexity = den > 0.0 ? clamp01(num / den) : 0.0;
  out.beta = complexityBeta(out.complexity, options_.kappa, options_.c0);
  out.inflation = options_.enabled ? 1.0 + (options_.max_inflation - 1.0) * out.beta : 1.0;
  return out;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
