/**
 * @file sensor_assessment.h
 * @brief The adaptive decisions of the fusion for each measurement, in one place: the
 * innovation gate (Eq. 3), the health indicator and state machine (Eq. 8), the environment
 * complexity inflation (Eq. 7), the mutual-information check (Eq. 6) feeding the composite
 * score, the reliability weights (Eq. 2) and the fault-tolerant mode. The estimator computes
 * the innovation against its unscented prediction (Eq. 5) and applies what this returns: accept
 * or not, the covariance scale and the weight of the residual (the robust loss of Eq. 4 is the
 * estimator's).
 *
 * Order for one measurement of sensor i:
 * 1. complexity: the front-end's figures enter the sensor's window; inflation_c = 1 + (max - 1)
 *    beta (1 when disabled);
 * 2. gate: the innovation nu and its covariance Sigma (prediction + nominal measurement
 *    covariance) against gamma sqrt(tr Sigma). Bypassed (accepted, still counted) while the
 *    sensor is Failed or Recovering, while the mode is Conservative, or after
 *    `gate_max_consecutive` rejections in a row, so a sensor whose prediction drifted during a
 *    fault cannot be locked out for ever (the re-anchoring limit then applies instead);
 * 3. health: d^2 = nu^T Sigma^-1 nu, the failure flags and the dropouts update Eq. 8 (a
 *    bypassed innovation enters with d^2 at most reanchor_sigma^2: it measures the drift of
 *    the prediction more than the sensor);
 * 4. score: Eq. 2 with the mutual-information penalty of the sensor as the extra term;
 * 5. covariance scale = inflation_c * sensorCovarianceScale(health state) (degraded
 *    inflation), the weight w_i over the sensors not Failed, capped at max_weight.
 *
 * Mutual information is evaluated on steps (the estimator calls endStep with the innovations
 * of every sensor that measured at one keyframe). The mode is decided over the sensors' health
 * and degeneracy after each measurement (decideMode).
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"
#include "dynamic_fusion_slam/core/fusion/environment_complexity.h"
#include "dynamic_fusion_slam/core/fusion/estimator.h"
#include "dynamic_fusion_slam/core/fusion/fault_mode.h"
#include "dynamic_fusion_slam/core/fusion/innovation_gate.h"
#include "dynamic_fusion_slam/core/fusion/mutual_information.h"
#include "dynamic_fusion_slam/core/fusion/reliability_weights.h"
#include "dynamic_fusion_slam/core/fusion/sensor_health.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// One measurement step of one sensor.
struct AssessmentInput {
  std::string sensor_id;
  SensorKind kind = SensorKind::Odometry;
  double t = 0.0;               ///< [s]
  bool valid = true;            ///< false: the front-end reported failure (no innovation)
  Eigen::VectorXd innovation;   ///< nu (empty: none)
  Eigen::MatrixXd covariance;   ///< Sigma of nu
  QualityFigures quality;
};

struct AssessmentResult {
  bool accept = false;          ///< fuse it
  bool gated = false;           ///< refused by the gate
  bool gate_bypassed = false;   ///< the gate would have refused it but was bypassed
  double mahalanobis_sq = -1.0;
  double covariance_scale = 1.0;
  double weight = 1.0;
  GateResult gate;
};

class SensorAssessment {
 public:
  explicit SensorAssessment(const AdaptiveFusionOptions& options);

  /// New parameters (dynamic_reconfigure); the histories are kept.
  void setOptions(const AdaptiveFusionOptions& options);
  const AdaptiveFusionOptions& options() const { return options_; }

  /// Judges one measurement (see the file comment).
  AssessmentResult assess(const AssessmentInput& in, FusionMode mode);
  /// Innovations of the sensors that measured at one keyframe, with their prediction shares
  /// (Eq. 6).
  void endStep(const std::map<std::string, InnovationSample>& innovations);
  /// Health timeouts at time @p now [s].
  void tick(double now);

  /// The mode over the known sensors, with their latest degeneracy (@p degeneracy by id).
  FusionMode decideMode(const std::map<std::string, SensorObservability>& observability);
  /// True right after the update that left Conservative.
  bool reanchor() const { return mode_tracker_.reanchor(); }
  const ModeDecision& lastDecision() const { return last_decision_; }

  /// Current weight of a sensor (1 when unknown), its health state (Healthy when unknown).
  double weight(const std::string& id) const;
  SensorState state(const std::string& id) const;
  /// Fills the adaptive fields of @p s (weight, score parts, MI, beta, health).
  void fillStatus(SensorStatus* s) const;
  /// Registers a sensor so it takes part in the weights and the timeouts before it measures.
  void ensureSensor(const std::string& id, SensorKind kind);

 private:
  struct PerSensor {
    SensorKind kind = SensorKind::Odometry;
    InnovationGate gate;
    EnvironmentComplexity complexity;
    SensorHealth health;
    int consecutive_gated = 0;
    bool last_gated = false;
    double last_inflation = 1.0;
  };
  PerSensor& sensor(const std::string& id, SensorKind kind);
  std::vector<std::string> fusedIds() const;

  AdaptiveFusionOptions options_;
  ReliabilityWeights reliability_;
  MutualInformation mutual_;
  ModeTracker mode_tracker_;
  ModeDecision last_decision_;
  std::map<std::string, PerSensor> sensors_;
  std::map<std::string, double> weights_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
