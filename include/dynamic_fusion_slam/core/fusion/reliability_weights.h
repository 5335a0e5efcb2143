/**
 * @file reliability_weights.h
 * @brief Online sensor reliability weights (the paper's Eq. 2).
 *
 * Per sensor i and per measurement step k a raw composite score
 *
 *     S_i,k = g_m * M_i,k + g_e * Q_i,k + g_f * F_i,k + E_i,k
 *
 * is formed from three parts (plus an optional extra penalty E, e.g. the mutual-information
 * penalty of Eq. 6):
 *
 * - **Mahalanobis part M** (dimensionless). With the innovation nu (measurement minus the
 *   prediction) and its covariance Sigma, d^2 = nu^T Sigma^-1 nu is chi-square with `dof`
 *   degrees of freedom for a consistent sensor, E[d^2] = dof. The part is its excess over that
 *   expectation, M = min(max(0, d^2 / dof - 1), kMaxMahalanobisPart): a consistent sensor
 *   scores ~0 (mean 2 f_6(6) = 0.224 for dof = 6), a sensor whose innovations are 3 sigma per component
 *   scores 8. No innovation this step (NaN, negative, dof < 1): M = 0.
 * - **Quality-change part Q** in [0, 6], from QualityFigures, each cue in [0, 1], summed.
 *   Three change cues, each against the sensor's own reference (mean mu and sample standard
 *   deviation sd of its previous K available figures) and counted only beyond its noise,
 *   z = change_z standard deviations (default 2):
 *   entropy drop max(0, mu_H - H - z sd_H) / mu_H; inlier-ratio drop max(0, mu_r - r - z sd_r);
 *   degeneracy rise max(0, D - mu_D - z sd_D) (D clamped to [0, 1]). Three absolute cues:
 *   frozen flag (1 when the input repeats); glare from the saturated-pixel share s with the
 *   threshold s_max = ReliabilityOptions::glare_saturated_share:
 *   min(1, max(0, (s - s_max) / s_max)), i.e. 0 up to the threshold and 1 from twice it (the
 *   simulator's glare of strength 0.8 saturates 21-30 %: cue 0.4-1); blur from the image's
 *   sharpness b (variance of the Laplacian) with the threshold
 *   b_min = ReliabilityOptions::blur_min_variance: min(1, max(0, (b_min - b) / (b_min / 2))),
 *   0 from the threshold up and 1 from half of it down (the simulator's blur of 4 px takes
 *   an outdoor view from ~1000 to ~2: cue 1; clean views of the three scenarios stay above
 *   110; a dark frame, whose Laplacian shrinks with its contrast, counts too).
 *   The references follow the sensor, so Q flags *changes*; a lasting degradation is caught
 *   by M and the failure flags. Degeneracy is a change cue, not a level: a front-end widens
 *   its covariance along a degenerate direction itself, so a LiDAR in a corridor (degeneracy
 *   0.9 for minutes) or a camera facing plain walls is not also down-weighted in every
 *   direction for it; becoming degenerate (fog, an opening) still counts. The dead zone keeps
 *   a healthy sensor's own scatter (a stereo camera's degeneracy 0.33-0.56 in the corridor)
 *   out of the score. A cue whose figure is not available (negative / NaN) or has no
 *   reference yet contributes 0.
 * - **Failure part F** in {0, 1}: 1 when the step carries any transient failure flag
 *   (front-end reported invalid, the measurement was gated, inputs were dropped since the
 *   previous one (quality.dropout_count > 0), the caller signals a timeout, or the image is
 *   past the full range of its glare or blur cue: imageFailure()). A saturated image cue is a
 *   failure, not only a quality drop, because such a camera's steps are biased rather than
 *   noisy: outdoor_park's 4 px blur (sharpness ~2) gave steps whose errors matched their
 *   covariance per step (5 mm) but leaned 3-8 mm the same way along x, so a weight ~0.5 from
 *   Q alone still pulled the state 5 cm off in 3 s; with F the camera is held at ~0.01 there.
 *
 * Smoothing with a temporal prior p = temporal_prior, over the last K = window_k raw scores:
 *
 *     S_smooth,k = p * S_smooth,k-1 + (1 - p) * mean(S_raw over the last K steps)
 *
 * (the first step uses the mean alone). The weights over the N sensors known are
 *
 *     w_i = max(min_weight, N * exp(-alpha S_i) / sum_j exp(-alpha S_j)),
 *
 * so equal scores give every sensor exactly 1 (healthy sensors fuse as plain inverse-
 * covariance weighting) and the weights sum to N before the lower bound. With the mechanism
 * disabled every weight is 1.
 *
 * Note: because the weights sum to N, a sensor with a high score pushes the others above 1
 * (with 3 sensors and one bad, the two good ones get ~1.5), i.e. their information is
 * boosted beyond their covariance. Two guards: weights(ids) takes the softmax over the
 * sensors actually fused (leave Failed ones out), and ReliabilityOptions::max_weight (default
 * +inf, the paper's formula; 1 keeps every covariance honest) caps the result. A weight w scales the sensor's squared whitened residual
 * (ceres::ScaledLoss with w, i.e. the residual by sqrt(w)).
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"
#include "dynamic_fusion_slam/core/types.h"

#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// Cap of the Mahalanobis part, so one wild innovation cannot dominate K steps of smoothing.
constexpr double kMaxMahalanobisPart = 25.0;

/// Options of ReliabilityWeights (the weights tab of cfg/Fusion.cfg).
struct ReliabilityOptions {
  bool enabled = true;
  double alpha = 1.0;
  int window_k = 10;
  double temporal_prior = 0.3;
  double mahalanobis_gain = 1.0;
  double entropy_gain = 1.0;
  double failure_gain = 5.0;
  double change_z = 2.0;
  double min_weight = 0.01;
  /// Cap; +inf by default (the paper's formula), the cfg's max_weight (1 by default) via from().
  double max_weight = std::numeric_limits<double>::infinity();
  /// Saturated-pixel share from which the glare cue of Q rises (cfg score_glare_saturated_share);
  /// by default the visual front-end's glare threshold visual::kMaxSaturatedShare. (0, 1].
  double glare_saturated_share = kDefaultGlareSaturatedShare;
  /// Sharpness (variance of the Laplacian) below which the blur cue of Q rises (cfg
  /// score_blur_min_variance); by default the visual front-end's blur threshold
  /// visual::kMinBlurVariance. > 0.
  double blur_min_variance = kDefaultBlurMinVariance;

  static ReliabilityOptions from(const AdaptiveFusionOptions& o);
  std::string validate() const;  ///< empty when valid
};

/// What the estimator knows about one measurement step of one sensor.
struct ReliabilityInput {
  double mahalanobis_sq = -1.0;  ///< d^2 = nu^T Sigma^-1 nu (negative / NaN: no innovation)
  int dof = 6;                   ///< dimension of nu
  QualityFigures quality;        ///< the front-end's figures (defaults: nothing available)
  bool invalid = false;          ///< the front-end reported failure (SensorMeasurement::valid false)
  bool gated = false;            ///< rejected by the innovation gate
  bool timeout = false;          ///< the sensor timed out before this step
  double extra_penalty = 0.0;    ///< added to S unweighted (e.g. the Eq. 6 penalty); NaN -> 0
};

/// The parts of one sensor's score after an update (the SensorStatus score_* fields).
struct ScoreParts {
  double mahalanobis = 0.0;  ///< M (before the gain)
  double quality = 0.0;      ///< Q (before the gain)
  double failure = 0.0;      ///< F (before the gain)
  double extra = 0.0;        ///< E
  double raw = 0.0;          ///< S_raw of this step
  double smoothed = 0.0;     ///< S_smooth after this step
};

/// M from d^2 and dof (see the file comment).
double mahalanobisPart(double mahalanobis_sq, int dof);

/// A figure's reference: mean and sample standard deviation of the sensor's previous K
/// available values (mean negative: no reference yet).
struct FigureReference {
  double mean = -1.0;
  double sd = 0.0;
  bool available() const { return std::isfinite(mean) && mean >= 0.0; }
};

/// The references of the change cues of Q.
struct QualityReferences {
  FigureReference entropy;
  FigureReference inlier;
  FigureReference degeneracy;
};

/// How far @p value lies below its reference beyond @p change_z standard deviations:
/// max(0, mean - value - z sd); 0 when the value (negative / NaN) or the reference is missing.
double dropBeyondNoise(double value, const FigureReference& ref, double change_z);

/// Q from the current figures, their references, the dead zone @p change_z and the glare and
/// blur thresholds (see the file comment; <= 0 or NaN: no such cue).
double qualityChangePart(const QualityFigures& q, const QualityReferences& ref, double change_z,
                         double glare_saturated_share = kDefaultGlareSaturatedShare,
                         double blur_min_variance = kDefaultBlurMinVariance);

/// The glare cue of Q in [0, 1] (0 when the share is not available).
double glareCue(double saturated_share, double glare_saturated_share);

/// The blur cue of Q in [0, 1] (0 when the sharpness is not available).
double blurCue(double blur, double blur_min_variance);

/// True when the image is past the full range of its glare cue (saturated share >= twice
/// @p glare_saturated_share) or of its blur cue (sharpness <= half @p blur_min_variance): a
/// transient failure flag of F. False when the figures are not available.
bool imageFailure(const QualityFigures& q, double glare_saturated_share, double blur_min_variance);

/// Largest score used by softmaxWeights (NaN / +inf scores are replaced by it, -inf by 0).
constexpr double kMaxScore = 1e6;

/// w_i = max(min_weight, N softmax(-alpha S)_i), computed with the smallest score subtracted
/// (no overflow). Empty in, empty out; alpha <= 0 or NaN gives all ones.
std::vector<double> softmaxWeights(const std::vector<double>& scores, double alpha,
                                   double min_weight,
                                   double max_weight = std::numeric_limits<double>::infinity());

/**
 * Keeps each sensor's recent raw scores and quality figures (by sensor_id) and computes the
 * weights over every sensor seen. Sensors update at their own rates; the weights always use
 * each sensor's latest smoothed score. Deterministic, O(K) per update.
 */
class ReliabilityWeights {
 public:
  explicit ReliabilityWeights(const ReliabilityOptions& options = ReliabilityOptions());

  /// One step of @p sensor_id; returns its parts and new smoothed score.
  ScoreParts update(const std::string& sensor_id, const ReliabilityInput& in);

  /// Weight of one sensor (1 when unknown or when disabled).
  double weight(const std::string& sensor_id) const;
  /// Weights of every known sensor.
  std::map<std::string, double> weights() const;
  /// Weights with the softmax over @p ids only (e.g. the sensors not Failed); an id never
  /// updated enters with score 0.
  std::map<std::string, double> weights(const std::vector<std::string>& ids) const;
  /// Latest smoothed score (0 when unknown).
  double score(const std::string& sensor_id) const;
  /// Latest parts (zeros when unknown).
  ScoreParts parts(const std::string& sensor_id) const;

  /// Forgets one sensor (it leaves the softmax), or all.
  void remove(const std::string& sensor_id) { sensors_.erase(sensor_id); }
  void reset() { sensors_.clear(); }
  const ReliabilityOptions& options() const { return options_; }
  void setOptions(const ReliabilityOptions& o) { options_ = o; }

 private:
  struct History {
    std::deque<double> raw;
    std::deque<double> entropy;  ///< available entropies of the previous steps
    std::deque<double> inlier;   ///< available inlier ratios of the previous steps
    std::deque<double> degeneracy;  ///< available degeneracies (clamped to 1) of the previous steps
    ScoreParts last;
    bool has_smoothed = false;
  };
  ReliabilityOptions options_;
  std::map<std::string, History> sensors_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
