#include "dynamic_fusion_slam/core/fusion/fault_mode.h"

#include "dynamic_fusion_slam/core/fusion/innovation_gate.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {

FaultModeOptions FaultModeOptions::from(const AdaptiveFusionOptions& o) {
  FaultModeOptions f;
  f.enabled = o.enable_fault_tolerance;
  f.degraded_inflation = o.degraded_inflation;
  f.velocity_decay = o.conservative_velocity_decay;
  f.reanchor_sigma = o.reanchor_sigma;
  f.degeneracy_threshold = o.degeneracy_threshold;
  f.conservative_exit_frames = o.conservative_exit_frames;
  return f;
}

std::string FaultModeOptions::validate() const {
  std::ostringstream why;
  if (!std::isfinite(degraded_inflation) || degraded_inflation < 1.0) why << "degraded_inflation must be >= 1; ";
  if (!std::isfinite(velocity_decay) || velocity_decay < 0.0) why << "velocity_decay must be >= 0; ";
  if (!std::isfinite(reanchor_sigma) || reanchor_sigma <= 0.0) why << "reanchor_sigma must be > 0; ";
  if (!std::isfinite(degeneracy_threshold) || degeneracy_threshold < 0.0 || degeneracy_threshold > 1.0) {
    why << "degeneracy_threshold must be in [0, 1]; ";
  }
  if (conservative_exit_frames < 1) why << "conservative_exit_frames must be >= 1; ";
  return why.str();
}

Mat3 observedTranslation(const SensorObservability& s, const FaultModeOptions& o) {
  if (!s.enabled || s.state == SensorState::Failed || s.kind == SensorKind::Imu) return Mat3::Zero();
  if (std::isfinite(s.degeneracy) && s.degeneracy > o.degeneracy_threshold) {
    const double n = s.degenerate_direction.norm();
    if (!std::isfinite(n) || n < 1e-9) return Mat3::Zero();
    const Vec3 d = s.degenerate_direction / n;
    return Mat3::Identity() - d * d.transpose();
  }
  return Mat3::Identity();
}

ModeDecision decideFusionMode(const std::vector<SensorObservability>& sensors,
                              const FaultModeOptions& o) {
  ModeDecision out;
  Mat3 sum = Mat3::Zero();
  bool all_healthy = true;
  std::ostringstream why;
  for (const auto& s : sensors) {
    sum += observedTranslation(s, o);
    if (!s.enabled) continue;
    const bool degenerate = std::isfinite(s.degeneracy) && s.degeneracy > o.degeneracy_threshold;
    if (s.state != SensorState::Healthy || degenerate) {
      all_healthy = false;
      why << s.sensor_id << " " << sensorStateName(s.state) << (degenerate ? " (degenerate)" : "") << "; ";
    }
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> es(sum);
  out.unobserved = Mat3::Zero();
  out.observed_rank = 0;
  for (int i = 0; i < 3; ++i) {
    if (es.eigenvalues()(i) >= kObservedEigenvalue) {
      ++out.observed_rank;
    } else {
      const Vec3 v = es.eigenvectors().col(i);
      out.unobserved += v * v.transpose();
    }
  }
  if (o.enabled && out.observed_rank < 3) {
    out.mode = FusionMode::Conservative;
    std::ostringstream r;
    r << (3 - out.observed_rank) << " translation direction(s) unobserved; " << why.str();
    out.reason = r.str();
  } else if (!all_healthy) {
    out.mode = FusionMode::Degraded;
    out.reason = why.str();
  } else {
    out.mode = FusionMode::Normal;
  }
  return out;
}

double sensorCovarianceScale(SensorState state, const FaultModeOptions& o) {
  if (!o.enabled) return 1.0;
  switch (state) {
    case SensorState::Healthy: return 1.0;
    case SensorState::Degraded:
    case SensorState::Recovering: return o.degraded_inflation;
    case SensorState::Failed: return std::numeric_limits<double>::infinity();
  }
  return 1.0;
}

Vec3 decayVelocity(const Vec3& v, const Mat3& unobserved, double decay, double dt) {
  if (!v.allFinite() || !unobserved.allFinite() || !std::isfinite(decay) || !std::isfinite(dt) ||
      dt <= 0.0 || decay <= 0.0) {
    return v;
  }
  return v - (1.0 - std::exp(-decay * dt)) * (unobserved * v);
}

ConservativeStep conservativePropagate(const Vec3& velocity, const Mat6& cov_pv,
                                       const Mat3& unobserved, double decay,
                                       double accel_noise_density, double dt) {
  ConservativeStep out;
  out.velocity = velocity;
  out.covariance = cov_pv;
  if (!velocity.allFinite() || !cov_pv.allFinite() || !unobserved.allFinite() ||
      !std::isfinite(dt) || dt <= 0.0 || !std::isfinite(accel_noise_density)) {
    return out;
  }
  out.velocity = decayVelocity(velocity, unobserved, decay, dt);
  out.velocity_correction = out.velocity - velocity;
  Mat6 F = Mat6::Identity();
  F.block<3, 3>(0, 3) = dt * Mat3::Identity();
  const double q = accel_noise_density * accel_noise_density;
  Mat6 Q = Mat6::Zero();
  Q.block<3, 3>(0, 0) = q * dt * dt * dt / 3.0 * Mat3::Identity();
  Q.block<3, 3>(0, 3) = q * dt * dt / 2.0 * Mat3::Identity();
  Q.block<3, 3>(3, 0) = q * dt * dt / 2.0 * Mat3::Identity();
  Q.block<3, 3>(3, 3) = q * dt * Mat3::Identity();
  out.covariance = F * cov_pv * F.transpose() + Q;
  out.covariance.block<3, 3>(3, 3) += out.velocity_correction * out.velocity_correction.transpose();
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose()).eval();
  return out;
}

FusionMode ModeTracker::update(const ModeDecision& d) {
  reanchor_ = false;
  if (d.mode == FusionMode::Conservative) {
    mode_ = FusionMode::Conservative;
    exit_count_ = 0;
    return mode_;
  }
  if (mode_ == FusionMode::Conservative) {
    if (++exit_count_ < std::max(options_.conservative_exit_frames, 1)) return mode_;
    reanchor_ = true;
    exit_count_ = 0;
  }
  mode_ = d.mode;
  return mode_;
}

LimitedCorrection limitReanchoring(const Eigen::VectorXd& delta, const Eigen::MatrixXd& covariance,
                                   double max_sigma) {
  LimitedCorrection out;
  const bool finite_delta = delta.allFinite();
  const double m2 = mahalanobisSquared(delta, covariance);
  if (!finite_delta || !std::isfinite(m2) || !std::isfinite(max_sigma) || max_sigma < 0.0) {
    out.valid = false;
    out.applied = Eigen::VectorXd::Zero(delta.size());
    out.remaining = finite_delta ? delta : Eigen::VectorXd::Zero(delta.size());
    out.scale = 0.0;
    out.mahalanobis = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.mahalanobis = std::sqrt(m2);
  out.scale = out.mahalanobis > max_sigma ? max_sigma / out.mahalanobis : 1.0;
  out.limited = out.scale < 1.0;
  out.applied = out.scale * delta;
  out.remaining = delta - out.applied;
  return out;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
