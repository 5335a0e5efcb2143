/**
 * @file mutual_information.h
 * @brief Cross-modal mutual information between the sensors' recent innovations (Eq. 6).
 *
 * Estimator: **Gaussian, from the correlation coefficient** (not a histogram). For two
 * jointly Gaussian scalars with correlation rho the mutual information is
 *
 *     I = -0.5 * log(1 - rho^2)   [nats].
 *
 * Each fusion step the estimator pushes the innovation vector of every sensor that measured
 * in that step (all of the same dimension d, e.g. the 6-vector of the relative-pose residual
 * against the common IMU prediction; sensors that observe the same motion share the
 * prediction's error, so their innovations correlate, while a sensor producing noise does
 * not). For a pair (a, b) the steps of the last `window` where both have a sample are used;
 * per component c the sample correlation rho_c gives I_c, and I_ab = mean_c I_c (a per-
 * component average, so tau does not depend on d; components with zero variance in either
 * stream are skipped). With n paired samples of independent streams E[rho^2] ~ 1/n, so the
 * estimate's floor is ~1/(2n) nats (0.017 for n = 30, below the default tau = 0.05).
 * |rho| is clamped to 1 - 1e-9 (I <= ~10.4 nats).
 *
 * Per sensor, I_a = mean over the other sensors b with at least `min_pairs` paired samples of
 * I_ab. A sensor with I_a < tau gets the score penalty mi_penalty (added to its Eq. 2 score);
 * a sensor with no usable pair yet (or the only sensor) gets none.
 *
 * **What health predicts.** Low information is evidence of disagreement only where the
 * sensors' covariances predict high information. Innovation a is nu_a = e_a + n_a (prediction
 * error plus the sensor's noise); when the step also gives, per component, the prediction's
 * share of the innovation variance f_a = P_cc / Sigma_cc, two healthy sensors correlate by at
 * most rho_ab = sqrt(f_a f_b) (equality when they share the prediction error; averaged over
 * the n paired steps), so E_ab = mean_c -0.5 log(1 - rho_ab,c^2). The estimate's own noise
 * is Fisher's: atanh(rho_hat) ~ N(atanh(rho), 1 / (n - 3)). The lowest information a healthy
 * pair shows is then L_ab = mean_c -0.5 log(1 - tanh(atanh(rho_ab,c) - z / sqrt(n - 3))^2)
 * (0 for a component where that is negative), z = significance_z. With the shares known the
 * penalty needs I_a < tau *and* I_a < L_a (means over the same partners as I_a).
 *
 * So a healthy sensor whose innovations are dominated by its own stated noise (f_a small: a
 * camera less precise than the IMU over its interval) is not penalised for the estimate's
 * noise floor (L_a = 0), while a sensor that states a tight covariance yet does not follow
 * the others falls below both. Without shares only tau applies, as in the paper.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"

#include <Eigen/Core>

#include <deque>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// Options of MutualInformation (the mutual_information tab of cfg/Fusion.cfg).
struct MutualInformationOptions {
  bool enabled = true;
  double tau = 0.05;        ///< [nats]
  int window = 30;          ///< steps kept
  double penalty = 2.0;     ///< score added below tau
  int min_pairs = 5;        ///< paired samples needed before a pair counts
  /// Standard deviations of the Fisher test against the health-predicted correlation (0: the
  /// prediction itself is the bound).
  double significance_z = 2.0;

  static MutualInformationOptions from(const AdaptiveFusionOptions& o);
  std::string validate() const;  ///< empty when valid
};

/// I = -0.5 log(1 - rho^2) of the sample correlation of @p a and @p b (same length >= 3,
/// finite entries only are paired); 0 when fewer than 3 pairs or a stream is constant.
double gaussianMutualInformation(const std::vector<double>& a, const std::vector<double>& b);

/// Sample correlation coefficient of the finite pairs of @p a and @p b (NaN when undefined).
double correlation(const std::vector<double>& a, const std::vector<double>& b);

/// One sensor's sample of one step.
struct InnovationSample {
  Eigen::VectorXd innovation;        ///< nu
  /// Per component, the prediction's share of the innovation variance, P_cc / Sigma_cc in
  /// [0, 1] (empty: not known).
  Eigen::VectorXd prediction_share;
};

/// Per component P_cc / Sigma_cc clamped to [0, 1] (@p Sigma = P + the measurement's
/// covariance); empty when the sizes differ or a diagonal entry is not finite and positive.
Eigen::VectorXd predictionShare(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Sigma);

/// Per-sensor outcome.
struct SensorInformation {
  double information = 0.0;  ///< I_a [nats]
  double expected = std::numeric_limits<double>::quiet_NaN();  ///< E_a [nats] (NaN: not known)
  double lower = std::numeric_limits<double>::quiet_NaN();     ///< L_a [nats] (NaN: not known)
  int pairs = 0;             ///< partners with enough paired samples
  double penalty = 0.0;      ///< penalty (0 when enough information, too few pairs, or disabled)
};

class MutualInformation {
 public:
  explicit MutualInformation(const MutualInformationOptions& options = MutualInformationOptions());

  /// One fusion step: the innovations of the sensors that measured in it. Vectors with a
  /// non-finite entry, or of a dimension different from the first one seen, are ignored.
  void addStep(const std::map<std::string, Eigen::VectorXd>& innovations);
  /// The same with each sensor's prediction shares (a share vector of another dimension, or
  /// with an entry outside [0, 1] or non-finite, counts as not known).
  void addStep(const std::map<std::string, InnovationSample>& samples);

  /// I_ab over the window (0 when fewer than min_pairs paired samples).
  double pairInformation(const std::string& a, const std::string& b) const;
  /// E_ab over the window (NaN when fewer than min_pairs paired samples or a paired step
  /// lacks the shares).
  double expectedPairInformation(const std::string& a, const std::string& b) const;
  /// L_ab over the window (NaN as for E_ab).
  double lowerPairInformation(const std::string& a, const std::string& b) const;
  /// Paired samples of a and b in the window.
  int pairedSamples(const std::string& a, const std::string& b) const;
  /// I_a, partner count and penalty of one sensor.
  SensorInformation sensor(const std::string& a) const;
  /// Every sensor present in the window.
  std::map<std::string, SensorInformation> evaluate() const;

  void reset() { steps_.clear(); dim_ = -1; }
  const MutualInformationOptions& options() const { return options_; }
  /// New options; the steps kept are trimmed to the new window at the next addStep().
  void setOptions(const MutualInformationOptions& o) { options_ = o; }

 private:
  MutualInformationOptions options_;
  /// Per component the mean of sqrt(f_a f_b) over the paired steps, and their count n; false
  /// when fewer than min_pairs or a paired step lacks the shares.
  bool expectedCorrelation(const std::string& a, const std::string& b, Eigen::VectorXd* rho,
                           int* n) const;
  /// E_ab and L_ab from one pass over the window; false as for expectedCorrelation.
  bool pairExpectation(const std::string& a, const std::string& b, double* expected,
                       double* lower) const;

  std::deque<std::map<std::string, InnovationSample>> steps_;
  int dim_ = -1;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
