/**
 * @file environment_complexity.h
 * @brief Environment complexity C_t and the covariance inflation it drives (Eq. 7).
 *
 * Per frame, four cues in [0, 1] (1 = hardest) are taken from the front-end's QualityFigures;
 * a cue whose figures are not available in a frame is left out of that frame:
 *
 * - feature density c_f = 1 - coverage when coverage (share of image cells with a feature) is
 *   available, else 1 - min(1, feature_count / feature_reference).
 * - motion saliency c_m = 1 - inlier_ratio (the share of the scene that does not move with the
 *   ego-motion: dynamic objects, mismatches); when no inlier ratio is available but
 *   tracked_count and feature_count are, 1 - min(1, tracked_count / feature_count).
 * - illumination variance c_i = min(1, std(illumination_mean over the window) /
 *   illumination_std_full), with illumination_std_full in grey levels (0..255 scale); needs
 *   at least two frames with an illumination figure.
 * - geometric structure c_g = degeneracy (0 well constrained .. 1 degenerate), clamped;
 *   available when the front-end filled hessian_eigenvalues or reports degeneracy > 0 (the
 *   default 0 with all-zero eigenvalues means "not computed").
 *
 * Over the sliding window of the last `window` frames each cue is the mean of its per-frame
 * values (illumination: the std above). C_t = sum_c w_c cue_c / sum_c w_c over the cues that
 * have values (default weights equal, 0.25 each); C_t = 0 when none has.
 *
 *     beta = 1 / (1 + exp(-kappa (C_t - C_0)))        in (0, 1)
 *     inflation = 1 + (max_inflation - 1) * beta      multiplies a measurement covariance
 *
 * Note beta(C_t = 0) = 1/(1 + exp(kappa C_0)) > 0 (0.076 with the defaults), as Eq. 7 says.
 * Disabled: inflation 1 (beta and C_t are still reported). One instance per sensor gives the
 * complexity that sensor sees (recommended); one fed by every sensor gives a global C_t.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"
#include "dynamic_fusion_slam/core/types.h"

#include <deque>
#include <string>

namespace dynamic_fusion_slam {
namespace core {

/// Options of EnvironmentComplexity (the complexity tab of cfg/Fusion.cfg; the cue weights and
/// normalisations are its complexity_weight_*, complexity_feature_reference and
/// complexity_illumination_std).
struct ComplexityOptions {
  bool enabled = true;
  double kappa = 5.0;
  double c0 = 0.5;
  int window = 20;                     ///< frames
  double max_inflation = 4.0;
  double feature_reference = 150.0;    ///< features for c_f = 0 when coverage is n/a
  double illumination_std_full = 32.0; ///< grey-level std giving c_i = 1
  double weight_feature = 0.25;
  double weight_motion = 0.25;
  double weight_illumination = 0.25;
  double weight_geometry = 0.25;

  static ComplexityOptions from(const AdaptiveFusionOptions& o);
  std::string validate() const;  ///< empty when valid
};

/// The cues over the window (negative: not available) and the results.
struct ComplexityCues {
  double feature = -1.0;
  double motion = -1.0;
  double illumination = -1.0;
  double geometry = -1.0;
  double complexity = 0.0;  ///< C_t
  double beta = 0.0;
  double inflation = 1.0;   ///< 1 when disabled
};

/// beta = 1 / (1 + exp(-kappa (c - c0))), overflow-safe.
double complexityBeta(double c, double kappa, double c0);

class EnvironmentComplexity {
 public:
  explicit EnvironmentComplexity(const ComplexityOptions& options = ComplexityOptions());

  /// Adds one frame's figures (a frame whose front-end failed may still be added: its figures
  /// describe the environment). Non-finite figures count as not available.
  void add(const QualityFigures& q);
  /// The cues, C_t, beta and the inflation factor over the current window.
  ComplexityCues evaluate() const;
  double inflation() const { return evaluate().inflation; }
  int frames() const { return static_cast<int>(frames_.size()); }
  void reset() { frames_.clear(); }
  const ComplexityOptions& options() const { return options_; }
  /// New options; the frames kept are re-evaluated with them (the window trims on add()).
  void setOptions(const ComplexityOptions& o) { options_ = o; }

 private:
  struct Frame {
    double feature = -1.0, motion = -1.0, illumination_mean = -1.0, geometry = -1.0;
  };
  ComplexityOptions options_;
  std::deque<Frame> frames_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
