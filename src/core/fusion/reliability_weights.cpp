#include "dynamic_fusion_slam/core/fusion/reliability_weights.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace {

double finiteOr(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

double meanOf(const std::deque<double>& d) {
  if (d.empty()) return -1.0;
  return std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
}

double sdOf(const std::deque<double>& d) {
  if (d.size() < 2) return 0.0;
  const double m = meanOf(d);
  double acc = 0.0;
  for (double v : d) acc += (v - m) * (v - m);
  return std::sqrt(acc / static_cast<double>(d.size() - 1));
}

FigureReference referenceOf(const std::deque<double>& d) {
  FigureReference r;
  if (d.empty()) return r;
  r.mean = meanOf(d);
  r.sd = sdOf(d);
  return r;
}

void pushBounded(std::deque<double>* d, double v, int k) {
  d->push_back(v);
  while (static_cast<int>(d->size()) > std::max(k, 1)) d->pop_front();
}

}  // namespace

ReliabilityOptions ReliabilityOptions::from(const AdaptiveFusionOptions& o) {
  ReliabilityOptions r;
  r.enabled = o.enable_adaptive_weights;
  r.alpha = o.alpha;
  r.window_k = o.window_k;
  r.temporal_prior = o.temporal_prior;
  r.mahalanobis_gain = o.score_mahalanobis_gain;
  r.entropy_gain = o.score_entropy_gain;
  r.failure_gain = o.score_failure_gain;
  r.change_z = o.score_change_z;
  r.glare_saturated_share = o.score_glare_saturated_share;
  r.blur_min_variance = o.score_blur_min_variance;
  r.min_weight = o.min_weight;
  r.max_weight = o.max_weight;
  return r;
}

std::string ReliabilityOptions::validate() const {
  std::ostringstream why;
  auto bad = [&](const char* n, double v, double lo, double hi) {
    if (!std::isfinite(v) || v < lo || v > hi) why << n << "=" << v << " not in [" << lo << ", " << hi << "]; ";
  };
  bad("alpha", alpha, 0.0, 20.0);
  if (window_k < 1) why << "window_k < 1; ";
  bad("temporal_prior", temporal_prior, 0.0, 0.99);
  bad("mahalanobis_gain", mahalanobis_gain, 0.0, 10.0);
  bad("entropy_gain", entropy_gain, 0.0, 10.0);
  bad("failure_gain", failure_gain, 0.0, 50.0);
  bad("change_z", change_z, 0.0, 10.0);
  bad("min_weight", min_weight, 0.0, 1.0);
  if (!(glare_saturated_share > 0.0 && glare_saturated_share <= 1.0)) {
    why << "glare_saturated_share=" << glare_saturated_share << " not in (0, 1]; ";
  }
  if (!(blur_min_variance > 0.0) || !std::isfinite(blur_min_variance)) {
    why << "blur_min_variance=" << blur_min_variance << " must be finite and > 0; ";
  }
  if (std::isnan(max_weight) || max_weight < min_weight || max_weight < 1.0) {
    why << "max_weight=" << max_weight << " must be >= 1 and >= min_weight; ";
  }
  return why.str();
}

double mahalanobisPart(double mahalanobis_sq, int dof) {
  if (!std::isfinite(mahalanobis_sq) || mahalanobis_sq < 0.0 || dof < 1) return 0.0;
  return std::min(std::max(0.0, mahalanobis_sq / dof - 1.0), kMaxMahalanobisPart);
}

double glareCue(double saturated_share, double glare_saturated_share) {
  if (!std::isfinite(saturated_share) || saturated_share < 0.0) return 0.0;
  if (!std::isfinite(glare_saturated_share) || glare_saturated_share <= 0.0) return 0.0;
  return std::min(1.0, std::max(0.0, (saturated_share - glare_saturated_share) / glare_saturated_share));
}

double blurCue(double blur, double blur_min_variance) {
  if (!std::isfinite(blur) || blur < 0.0) return 0.0;
  if (!std::isfinite(blur_min_variance) || blur_min_variance <= 0.0) return 0.0;
  return std::min(1.0, std::max(0.0, (blur_min_variance - blur) / (0.5 * blur_min_variance)));
}

bool imageFailure(const QualityFigures& q, double glare_saturated_share, double blur_min_variance) {
  return glareCue(q.saturated_share, glare_saturated_share) >= 1.0 ||
         blurCue(q.blur, blur_min_variance) >= 1.0;
}

double dropBeyondNoise(double value, const FigureReference& ref, double change_z) {
  if (!std::isfinite(value) || value < 0.0 || !ref.available()) return 0.0;
  const double z = std::isfinite(change_z) ? std::max(change_z, 0.0) : 0.0;
  const double sd = std::isfinite(ref.sd) ? std::max(ref.sd, 0.0) : 0.0;
  return std::max(0.0, ref.mean - value - z * sd);
}

double qualityChangePart(const QualityFigures& q, const QualityReferences& ref, double change_z,
                         double glare_saturated_share, double blur_min_variance) {
  double part = 0.0;
  if (ref.entropy.available() && ref.entropy.mean > 0.0) {
    part += std::min(1.0, dropBeyondNoise(q.entropy, ref.entropy, change_z) / ref.entropy.mean);
  }
  part += std::min(1.0, dropBeyondNoise(q.inlier_ratio, ref.inlier, change_z));
  // A rise of the degeneracy is a drop of (1 - degeneracy).
  if (std::isfinite(q.degeneracy) && q.degeneracy >= 0.0 && ref.degeneracy.available()) {
    const double d = std::min(q.degeneracy, 1.0);
    FigureReference well;
    well.mean = 1.0 - std::min(ref.degeneracy.mean, 1.0);
    well.sd = ref.degeneracy.sd;
    part += std::min(1.0, dropBeyondNoise(1.0 - d, well, change_z));
  }
  if (q.frozen) part += 1.0;
  part += glareCue(q.saturated_share, glare_saturated_share);
  part += blurCue(q.blur, blur_min_variance);
  return part;
}

std::vector<double> softmaxWeights(const std::vector<double>& scores, double alpha,
                                   double min_weight, double max_weight) {
  std::vector<double> w(scores.size(), 1.0);
  if (scores.empty()) return w;
  if (!std::isfinite(alpha) || alpha <= 0.0) {
    const double lo = std::isfinite(min_weight) ? min_weight : 0.0;
    const double cap = std::isnan(max_weight) ? 1.0 : std::max(max_weight, lo);
    for (double& wi : w) wi = std::min(wi, cap);
    return w;
  }
  std::vector<double> s(scores.size());
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const double v = scores[i];
    s[i] = std::isnan(v) || v > kMaxScore ? kMaxScore : (v < -kMaxScore ? -kMaxScore : v);
  }
  const double smin = *std::min_element(s.begin(), s.end());
  double sum = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    w[i] = std::exp(-alpha * (s[i] - smin));
    sum += w[i];
  }
  const double n = static_cast<double>(s.size());
  const double lo = std::isfinite(min_weight) ? min_weight : 0.0;
  const double hi = std::isnan(max_weight) ? std::numeric_limits<double>::infinity()
                                            : std::max(max_weight, lo);
  for (double& wi : w) wi = std::min(hi, std::max(lo, n * wi / sum));
  return w;
}

ReliabilityWeights::ReliabilityWeights(const ReliabilityOptions& options) : options_(options) {}

ScoreParts ReliabilityWeights::update(const std::string& sensor_id, const ReliabilityInput& in) {
  History& h = sensors_[sensor_id];
  const int k = std::max(options_.window_k, 1);
  ScoreParts p;
  p.mahalanobis = mahalanobisPart(in.mahalanobis_sq, in.dof);
  QualityReferences ref;
  ref.entropy = referenceOf(h.entropy);
  ref.inlier = referenceOf(h.inlier);
  ref.degeneracy = referenceOf(h.degeneracy);
  p.quality = in.invalid ? 0.0
                         : qualityChangePart(in.quality, ref, options_.change_z,
                                             options_.glare_saturated_share,
                                             options_.blur_min_variance);
  const bool image_failure =
      !in.invalid &&
      imageFailure(in.quality, options_.glare_saturated_share, options_.blur_min_variance);
  p.failure =
      (in.invalid || in.gated || in.timeout || in.quality.dropout_count > 0 || image_failure)
          ? 1.0
          : 0.0;
  p.extra = std::max(0.0, finiteOr(in.extra_penalty, 0.0));
  p.raw = finiteOr(options_.mahalanobis_gain, 0.0) * p.mahalanobis +
          finiteOr(options_.entropy_gain, 0.0) * p.quality +
          finiteOr(options_.failure_gain, 0.0) * p.failure + p.extra;

  pushBounded(&h.raw, p.raw, k);
  const double mean_k = meanOf(h.raw);
  const double prior = std::min(std::max(finiteOr(options_.temporal_prior, 0.0), 0.0), 0.99);
  p.smoothed = h.has_smoothed ? prior * h.last.smoothed + (1.0 - prior) * mean_k : mean_k;
  h.has_smoothed = true;

  // The references take this step's figures only when the front-end vouched for them.
  if (!in.invalid) {
    if (std::isfinite(in.quality.entropy) && in.quality.entropy >= 0.0) {
      pushBounded(&h.entropy, in.quality.entropy, k);
    }
    if (std::isfinite(in.quality.inlier_ratio) && in.quality.inlier_ratio >= 0.0) {
      pushBounded(&h.inlier, in.quality.inlier_ratio, k);
    }
    if (std::isfinite(in.quality.degeneracy) && in.quality.degeneracy >= 0.0) {
      pushBounded(&h.degeneracy, std::min(in.quality.degeneracy, 1.0), k);
    }
  }
  h.last = p;
  return p;
}

std::map<std::string, double> ReliabilityWeights::weights(const std::vector<std::string>& ids) const {
  std::map<std::string, double> out;
  std::vector<std::string> unique;
  for (const auto& id : ids) {
    if (std::find(unique.begin(), unique.end(), id) == unique.end()) unique.push_back(id);
  }
  std::vector<double> scores;
  scores.reserve(unique.size());
  for (const auto& id : unique) scores.push_back(score(id));
  const std::vector<double> w =
      options_.enabled
          ? softmaxWeights(scores, options_.alpha, options_.min_weight, options_.max_weight)
          : std::vector<double>(scores.size(), 1.0);
  for (std::size_t i = 0; i < unique.size(); ++i) out[unique[i]] = w[i];
  return out;
}

std::map<std::string, double> ReliabilityWeights::weights() const {
  std::vector<std::string> ids;
  ids.reserve(sensors_.size());
  for (const auto& kv : sensors_) ids.push_back(kv.first);
  return weights(ids);
}

double ReliabilityWeights::weight(const std::string& sensor_id) const {
  if (!options_.enabled) return 1.0;
  const auto w = weights();
  const auto it = w.find(sensor_id);
  return it == w.end() ? 1.0 : it->second;
}

double ReliabilityWeights::score(const std::string& sensor_id) const {
  const auto it = sensors_.find(sensor_id);
  return it == sensors_.end() ? 0.0 : it->second.last.smoothed;
}

ScoreParts ReliabilityWeights::parts(const std::string& sensor_id) const {
  const auto it = sensors_.find(sensor_id);
  return it == sensors_.end() ? ScoreParts() : it->second.last;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
