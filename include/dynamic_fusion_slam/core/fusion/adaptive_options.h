/**
 * @file adaptive_options.h
 * @brief Every parameter of cfg/Fusion.cfg in one plain struct: the same names, defaults and
 * ranges, including the enable_* switches of each adaptive mechanism.
 *
 * The fusion nodelet's dynamic_reconfigure callback copies FusionConfig field by field into
 * this struct and hands it to the core; the core never sees ROS types. Each mechanism's own
 * options struct (ReliabilityOptions, GateOptions, ...) is built from it by its `from()`.
 *
 * With staticFusion() every adaptive mechanism is off and the weights are fixed at 1: the
 * estimator is then plain inverse-covariance fusion, the baseline every comparison uses.
 */
#pragma once

#include <string>

namespace dynamic_fusion_slam {
namespace core {

/// Default glare threshold of Eq. 2's quality cue (score_glare_saturated_share): the visual
/// front-end's glare threshold visual::kMaxSaturatedShare (a test keeps them equal; the fusion
/// core does not include the OpenCV-based visual headers).
constexpr double kDefaultGlareSaturatedShare = 0.15;
/// Default blur threshold of Eq. 2's quality cue (score_blur_min_variance): the visual
/// front-end's visual::kMinBlurVariance (a test keeps them equal).
constexpr double kDefaultBlurMinVariance = 30.0;

/// Mirror of cfg/Fusion.cfg. Units as in the cfg; ranges in brackets are the cfg's min..max.
struct AdaptiveFusionOptions {
  // --- weights (Eq. 2) -------------------------------------------------------------------
  bool enable_adaptive_weights = true;  ///< off: every weight is 1
  double alpha = 1.0;                   ///< softmax temperature [0, 20]
  int window_k = 10;                    ///< steps K of score smoothing [1, 200]
  double temporal_prior = 0.3;          ///< penalty on abrupt score jumps [0, 0.99]
  double score_mahalanobis_gain = 1.0;  ///< g_m [0, 10]
  double score_entropy_gain = 1.0;      ///< g_e [0, 10]
  double score_failure_gain = 5.0;      ///< g_f [0, 50]
  double score_change_z = 2.0;          ///< dead zone of Q's change cues [standard deviations] [0, 10]
  double score_glare_saturated_share = kDefaultGlareSaturatedShare;  ///< Q's glare cue [0.01, 1]
  double score_blur_min_variance = kDefaultBlurMinVariance;          ///< Q's blur cue [0.1, 10000]
  double min_weight = 0.01;             ///< lower bound on a weight [0, 1]
  /// Cap of a weight: 1, the weights only ever down-weight a sensor's stated covariance; 100,
  /// the paper's softmax as it is (the sensors' weights sum to their number) [1, 100]
  double max_weight = 1.0;

  // --- innovation gate (Eq. 3) -----------------------------------------------------------
  bool enable_innovation_gate = true;
  double gamma = 3.0;      ///< gate width [0.5, 20]
  bool adapt_gamma = true;
  double gamma_min = 2.0;  ///< [0.5, 20]
  double gamma_max = 6.0;  ///< [0.5, 50]
  /// Gated measurements of a sensor in a row after which the next one is let through, so a
  /// sensor whose prediction drifted during a fault is not locked out for ever [1, 100]
  int gate_max_consecutive = 3;

  // --- robust loss (Eq. 4) ---------------------------------------------------------------
  bool enable_robust_loss = true;
  double lambda_robust = 0.5;  ///< [0, 10], in 1/(standard deviation) of the whitened residual

  // --- unscented transform (Eq. 5) -------------------------------------------------------
  bool enable_unscented = true;
  double ut_alpha = 1.0;  ///< [1e-3, 1]
  double ut_beta = 2.0;   ///< [0, 4]
  double ut_kappa = 0.0;  ///< [-3, 3]

  // --- mutual information (Eq. 6) --------------------------------------------------------
  bool enable_mutual_information = true;
  double tau = 0.05;        ///< threshold [nats] [0, 5]
  int mi_window = 30;       ///< steps [5, 500]
  double mi_penalty = 2.0;  ///< score added below tau [0, 20]
  double mi_significance_z = 2.0;  ///< ... and significantly below what the covariances predict [0, 10]

  // --- environment complexity (Eq. 7) ----------------------------------------------------
  bool enable_complexity = true;
  double kappa = 5.0;          ///< [0, 50]
  double c0 = 0.5;             ///< [0, 1]
  int complexity_window = 20;  ///< frames [1, 500]
  double max_inflation = 4.0;  ///< covariance scale at beta = 1 [1, 100]
  /// C_t's cue weights (feature density, motion saliency, illumination variance, geometric
  /// structure) [0, 1] each, normalised by their sum (not all 0).
  double complexity_weight_feature = 0.25;
  double complexity_weight_motion = 0.25;
  double complexity_weight_illumination = 0.25;
  double complexity_weight_geometry = 0.25;
  double complexity_feature_reference = 150.0;  ///< features for c_f = 0 without coverage [1, 10000]
  double complexity_illumination_std = 32.0;    ///< grey-level std giving c_i = 1 [1, 255]

  // --- health (Eq. 8) --------------------------------------------------------------------
  bool enable_health = true;
  double lambda_1 = 1.0;             ///< [0, 100]
  double lambda_2 = 1.0;             ///< [0, 100]
  double lambda_3 = 0.5;             ///< [0, 100]
  int health_window = 20;            ///< T in measurements [2, 500]
  double degraded_threshold = 2.0;   ///< [0, 1000]
  double failed_threshold = 5.0;     ///< [0, 1000]
  double sensor_timeout = 0.5;       ///< [s] [0.05, 10]
  int recovery_frames = 5;           ///< [1, 100]

  // --- fault tolerance -------------------------------------------------------------------
  bool enable_fault_tolerance = true;
  double degraded_inflation = 4.0;           ///< [1, 1000]
  double conservative_velocity_decay = 0.2;  ///< [1/s] [0, 5]
  double reanchor_sigma = 3.0;               ///< [0.5, 20]
  double degeneracy_threshold = 0.5;  ///< above: a sensor observes a subspace only [0, 1]
  int conservative_exit_frames = 1;   ///< non-conservative decisions to leave Conservative [1, 100]

  // --- solver ----------------------------------------------------------------------------
  int window_size = 10;               ///< keyframes [2, 100]
  double solver_time_budget = 0.02;   ///< [s] [0.001, 1]
  int max_iterations = 10;            ///< [1, 200]

  /**
   * Empty when valid, otherwise every problem found ("; "-separated): a value outside its cfg
   * range or non-finite, gamma_min > gamma_max, degraded_threshold > failed_threshold, every
   * complexity cue weight 0.
   */
  std::string validate() const;

  /// A copy with every value forced into its cfg range (NaN -> the default), gamma_max raised
  /// to gamma_min and failed_threshold raised to degraded_threshold when they cross, and the
  /// complexity cue weights back at their defaults when all are 0; what a dynamic_reconfigure
  /// callback does before handing the options on. Always validates.
  AdaptiveFusionOptions clamped() const;

  /**
   * A copy with every adaptive mechanism off: adaptive weights (all weights 1), innovation
   * gate, adapt_gamma, robust loss, unscented transform (linearised propagation), mutual
   * information, complexity inflation, health state machine and fault tolerance. The
   * numeric parameters keep their values, so switching one mechanism back on is a one-field
   * change (the ablation studies).
   */
  AdaptiveFusionOptions staticFusion() const;

  /// True when at least one adaptive mechanism is on.
  bool anyAdaptive() const;

  /// True when the complexity cue weights sum to more than 0 (NaN: false).
  bool complexityWeightsSet() const;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
