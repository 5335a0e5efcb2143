#include "dynamic_fusion_slam/core/fusion/sensor_assessment.h"

#include <cmath>

namespace dynamic_fusion_slam {
namespace core {

SensorAssessment::SensorAssessment(const AdaptiveFusionOptions& options)
    : options_(options),
      reliability_(ReliabilityOptions::from(options)),
      mutual_(MutualInformationOptions::from(options)),
      mode_tracker_(FaultModeOptions::from(options)) {}

void SensorAssessment::setOptions(const AdaptiveFusionOptions& options) {
  options_ = options;
  reliability_.setOptions(ReliabilityOptions::from(options));
  mutual_.setOptions(MutualInformationOptions::from(options));
  mode_tracker_.setOptions(FaultModeOptions::from(options));
  for (auto& kv : sensors_) {
    kv.second.gate.setOptions(GateOptions::from(options));
    kv.second.complexity.setOptions(ComplexityOptions::from(options));
    kv.second.health.setOptions(HealthOptions::from(options));
  }
}

SensorAssessment::PerSensor& SensorAssessment::sensor(const std::string& id, SensorKind kind) {
  auto it = sensors_.find(id);
  if (it != sensors_.end()) return it->second;
  PerSensor s{kind,
              InnovationGate(GateOptions::from(options_)),
              EnvironmentComplexity(ComplexityOptions::from(options_)),
              SensorHealth(HealthOptions::from(options_)),
              0,
              false,
              1.0};
  return sensors_.emplace(id, std::move(s)).first->second;
}

void SensorAssessment::ensureSensor(const std::string& id, SensorKind kind) { sensor(id, kind); }

std::vector<std::string> SensorAssessment::fusedIds() const {
  std::vector<std::string> ids;
  for (const auto& kv : sensors_) {
    if (kv.second.health.state() != SensorState::Failed) ids.push_back(kv.first);
  }
  return ids;
}

AssessmentResult SensorAssessment::assess(const AssessmentInput& in, FusionMode mode) {
  PerSensor& s = sensor(in.sensor_id, in.kind);
  AssessmentResult out;

  // 1. Environment complexity (the figures describe the scene even when the front-end failed).
  s.complexity.add(in.quality);
  const ComplexityCues cues = s.complexity.evaluate();

  // 2. Gate.
  const bool has_innovation = in.valid && in.innovation.size() > 0 &&
                              in.innovation.size() == in.covariance.rows() &&
                              in.covariance.rows() == in.covariance.cols();
  bool gated = false;
  if (has_innovation) {
    out.gate = s.gate.test(in.innovation, in.covariance);
    out.mahalanobis_sq = mahalanobisSquared(in.innovation, in.covariance);
    if (!out.gate.valid || !std::isfinite(out.mahalanobis_sq)) {
      gated = true;  // an innovation that cannot be judged is not fused
    } else if (!out.gate.accept) {
      const SensorState st = s.health.state();
      const bool bypass = st == SensorState::Failed || st == SensorState::Recovering ||
                          mode == FusionMode::Conservative ||
                          s.consecutive_gated >= options_.gate_max_consecutive;
      if (bypass) {
        out.gate_bypassed = true;
      } else {
        gated = true;
      }
    }
  }
  s.consecutive_gated = gated ? s.consecutive_gated + 1 : 0;
  s.last_gated = gated;
  out.gated = gated;

  // A bypassed innovation mostly measures the drift of the prediction (the sensor was away, or
  // the state drifted in conservative mode), not the sensor: health and score see it at most
  // at the re-anchoring bound, the limit the estimator applies to its correction.
  double d2 = out.mahalanobis_sq;
  if (out.gate_bypassed) d2 = std::min(d2, options_.reanchor_sigma * options_.reanchor_sigma);

  // 3. Health (Eq. 8).
  HealthObservation obs;
  obs.t = in.t;
  obs.mahalanobis_sq = has_innovation && !gated ? d2 : -1.0;
  obs.dof = has_innovation ? static_cast<int>(in.innovation.size()) : 6;
  obs.invalid = !in.valid;
  obs.gated = gated;
  obs.dropout_count = in.quality.dropout_count;
  s.health.update(obs);

  // 4. Score (Eq. 2) with the mutual-information penalty (Eq. 6).
  ReliabilityInput ri;
  ri.mahalanobis_sq = has_innovation ? d2 : -1.0;
  ri.dof = obs.dof;
  ri.quality = in.quality;
  ri.invalid = !in.valid;
  ri.gated = gated;
  ri.extra_penalty = mutual_.sensor(in.sensor_id).penalty;
  reliability_.update(in.sensor_id, ri);
  weights_ = reliability_.weights(fusedIds());

  // 5. What the estimator applies.
  s.last_inflation = cues.inflation;
  out.covariance_scale =
      cues.inflation * sensorCovarianceScale(s.health.state(), FaultModeOptions::from(options_));
  out.weight = weight(in.sensor_id);
  out.accept = in.valid && has_innovation && !gated && std::isfinite(out.covariance_scale);
  return out;
}

void SensorAssessment::endStep(const std::map<std::string, InnovationSample>& innovations) {
  if (!innovations.empty()) mutual_.addStep(innovations);
}

void SensorAssessment::tick(double now) {
  for (auto& kv : sensors_) kv.second.health.tick(now);
  weights_ = reliability_.weights(fusedIds());
}

FusionMode SensorAssessment::decideMode(
    const std::map<std::string, SensorObservability>& observability) {
  std::vector<SensorObservability> list;
  for (const auto& kv : sensors_) {
    SensorObservability o;
    auto it = observability.find(kv.first);
    if (it != observability.end()) o = it->second;
    o.sensor_id = kv.first;
    o.kind = kv.second.kind;
    o.state = kv.second.health.state();
    list.push_back(o);
  }
  last_decision_ = decideFusionMode(list, FaultModeOptions::from(options_));
  return mode_tracker_.update(last_decision_);
}

double SensorAssessment::weight(const std::string& id) const {
  auto it = weights_.find(id);
  if (it != weights_.end()) return it->second;
  auto s = sensors_.find(id);
  if (s != sensors_.end() && s->second.health.state() == SensorState::Failed) return 0.0;
  return 1.0;
}

SensorState SensorAssessment::state(const std::string& id) const {
  auto it = sensors_.find(id);
  return it == sensors_.end() ? SensorState::Healthy : it->second.health.state();
}

void SensorAssessment::fillStatus(SensorStatus* st) const {
  auto it = sensors_.find(st->sensor_id);
  if (it == sensors_.end()) return;
  const PerSensor& s = it->second;
  const ScoreParts parts = reliability_.parts(st->sensor_id);
  st->weight = weight(st->sensor_id);
  st->score = parts.smoothed;
  st->score_mahalanobis = parts.mahalanobis;
  st->score_entropy = parts.quality;
  st->score_failure = parts.failure;
  const SensorInformation info = mutual_.sensor(st->sensor_id);
  st->mutual_information = info.information;
  st->mutual_information_floor = std::isfinite(info.lower) ? info.lower : -1.0;
  st->complexity_beta = s.complexity.evaluate().beta;
  st->gated = s.last_gated;
  const HealthReport& h = s.health.report();
  st->state = h.state;
  st->health = h.h;
  st->std_term = h.std_term;
  st->innovation_rate_term = h.rate_term;
  st->dropout_term = h.dropout_term;
  st->dropouts = h.dropouts;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
