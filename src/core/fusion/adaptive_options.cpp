#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace {

/// Calls fd(name, double&, lo, hi) for every double and fi(name, int&, lo, hi) for every int
/// parameter of cfg/Fusion.cfg with its range. O is const or non-const AdaptiveFusionOptions.
template <class O, class FD, class FI>
void forEachRange(O& o, FD fd, FI fi) {
  fd("alpha", o.alpha, 0.0, 20.0);
  fi("window_k", o.window_k, 1, 200);
  fd("temporal_prior", o.temporal_prior, 0.0, 0.99);
  fd("score_mahalanobis_gain", o.score_mahalanobis_gain, 0.0, 10.0);
  fd("score_entropy_gain", o.score_entropy_gain, 0.0, 10.0);
  fd("score_failure_gain", o.score_failure_gain, 0.0, 50.0);
  fd("score_change_z", o.score_change_z, 0.0, 10.0);
  fd("score_glare_saturated_share", o.score_glare_saturated_share, 0.01, 1.0);
  fd("score_blur_min_variance", o.score_blur_min_variance, 0.1, 10000.0);
  fd("min_weight", o.min_weight, 0.0, 1.0);
  fd("max_weight", o.max_weight, 1.0, 100.0);
  fd("gamma", o.gamma, 0.5, 20.0);
  fd("gamma_min", o.gamma_min, 0.5, 20.0);
  fd("gamma_max", o.gamma_max, 0.5, 50.0);
  fi("gate_max_consecutive", o.gate_max_consecutive, 1, 100);
  fd("lambda_robust", o.lambda_robust, 0.0, 10.0);
  fd("ut_alpha", o.ut_alpha, 1e-3, 1.0);
  fd("ut_beta", o.ut_beta, 0.0, 4.0);
  fd("ut_kappa", o.ut_kappa, -3.0, 3.0);
  fd("tau", o.tau, 0.0, 5.0);
  fi("mi_window", o.mi_window, 5, 500);
  fd("mi_penalty", o.mi_penalty, 0.0, 20.0);
  fd("mi_significance_z", o.mi_significance_z, 0.0, 10.0);
  fd("kappa", o.kappa, 0.0, 50.0);
  fd("c0", o.c0, 0.0, 1.0);
  fi("complexity_window", o.complexity_window, 1, 500);
  fd("max_inflation", o.max_inflation, 1.0, 100.0);
  fd("complexity_weight_feature", o.complexity_weight_feature, 0.0, 1.0);
  fd("complexity_weight_motion", o.complexity_weight_motion, 0.0, 1.0);
  fd("complexity_weight_illumination", o.complexity_weight_illumination, 0.0, 1.0);
  fd("complexity_weight_geometry", o.complexity_weight_geometry, 0.0, 1.0);
  fd("complexity_feature_reference", o.complexity_feature_reference, 1.0, 10000.0);
  fd("complexity_illumination_std", o.complexity_illumination_std, 1.0, 255.0);
  fd("lambda_1", o.lambda_1, 0.0, 100.0);
  fd("lambda_2", o.lambda_2, 0.0, 100.0);
  fd("lambda_3", o.lambda_3, 0.0, 100.0);
  fi("health_window", o.health_window, 2, 500);
  fd("degraded_threshold", o.degraded_threshold, 0.0, 1000.0);
  fd("failed_threshold", o.failed_threshold, 0.0, 1000.0);
  fd("sensor_timeout", o.sensor_timeout, 0.05, 10.0);
  fi("recovery_frames", o.recovery_frames, 1, 100);
  fd("degraded_inflation", o.degraded_inflation, 1.0, 1000.0);
  fd("conservative_velocity_decay", o.conservative_velocity_decay, 0.0, 5.0);
  fd("reanchor_sigma", o.reanchor_sigma, 0.5, 20.0);
  fd("degeneracy_threshold", o.degeneracy_threshold, 0.0, 1.0);
  fi("conservative_exit_frames", o.conservative_exit_frames, 1, 100);
  fi("window_size", o.window_size, 2, 100);
  fd("solver_time_budget", o.solver_time_budget, 0.001, 1.0);
  fi("max_iterations", o.max_iterations, 1, 200);
}

}  // namespace

std::string AdaptiveFusionOptions::validate() const {
  std::ostringstream why;
  auto add = [&why](const std::string& s) {
    if (why.tellp() > 0) why << "; ";
    why << s;
  };
  forEachRange(
      *this,
      [&](const char* name, double v, double lo, double hi) {
        if (!std::isfinite(v) || v < lo || v > hi) {
          std::ostringstream s;
          s << name << "=" << v << " outside [" << lo << ", " << hi << "]";
          add(s.str());
        }
      },
      [&](const char* name, int v, int lo, int hi) {
        if (v < lo || v > hi) {
          std::ostringstream s;
          s << name << "=" << v << " outside [" << lo << ", " << hi << "]";
          add(s.str());
        }
      });
  if (gamma_min > gamma_max) add("gamma_min > gamma_max");
  if (degraded_threshold > failed_threshold) add("degraded_threshold > failed_threshold");
  if (!complexityWeightsSet()) add("every complexity cue weight is 0");
  return why.str();
}

AdaptiveFusionOptions AdaptiveFusionOptions::clamped() const {
  AdaptiveFusionOptions out = *this;
  const AdaptiveFusionOptions defaults;
  // Defaults visited in the same order as out's fields.
  std::vector<double> dd;
  forEachRange(
      defaults, [&](const char*, double v, double, double) { dd.push_back(v); },
      [](const char*, int, int, int) {});
  std::size_t id = 0;
  forEachRange(
      out,
      [&](const char*, double& v, double lo, double hi) {
        v = std::isfinite(v) ? std::min(std::max(v, lo), hi) : dd[id];
        ++id;
      },
      [](const char*, int& v, int lo, int hi) { v = std::min(std::max(v, lo), hi); });
  out.gamma_max = std::max(out.gamma_max, out.gamma_min);
  out.failed_threshold = std::max(out.failed_threshold, out.degraded_threshold);
  if (!out.complexityWeightsSet()) {
    out.complexity_weight_feature = defaults.complexity_weight_feature;
    out.complexity_weight_motion = defaults.complexity_weight_motion;
    out.complexity_weight_illumination = defaults.complexity_weight_illumination;
    out.complexity_weight_geometry = defaults.complexity_weight_geometry;
  }
  return out;
}

AdaptiveFusionOptions AdaptiveFusionOptions::staticFusion() const {
  AdaptiveFusionOptions out = *this;
  out.enable_adaptive_weights = false;
  out.enable_innovation_gate = false;
  out.adapt_gamma = false;
  out.enable_robust_loss = false;
  out.enable_unscented = false;
  out.enable_mutual_information = false;
  out.enable_complexity = false;
  out.enable_health = false;
  out.enable_fault_tolerance = false;
  return out;
}

bool AdaptiveFusionOptions::complexityWeightsSet() const {
  return complexity_weight_feature + complexity_weight_motion + complexity_weight_illumination +
             complexity_weight_geometry > 0.0;
}

bool AdaptiveFusionOptions::anyAdaptive() const {
  return enable_adaptive_weights || enable_innovation_gate || adapt_gamma || enable_robust_loss ||
         enable_unscented || enable_mutual_information || enable_complexity || enable_health ||
         enable_fault_tolerance;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
