// AdaptiveFusionOptions mirrors cfg/Fusion.cfg: names, defaults, ranges, switches.
#include "dynamic_fusion_slam/core/fusion/adaptive_options.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <string>

using dynamic_fusion_slam::core::AdaptiveFusionOptions;

namespace {

struct CfgParam {
  std::string type, def, lo, hi;
};

std::map<std::string, CfgParam> parseCfg() {
  std::ifstream in(std::string(DFS_SOURCE_DIR) + "/cfg/Fusion.cfg");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // group.add("name", type, 0, "description", default[, min, max])
  const std::regex re(R"re(\.add\("(\w+)",\s*(bool_t|double_t|int_t),\s*0,\s*"[^"]*",\s*([^,\)]+)(?:,\s*([^,\)]+),\s*([^,\)]+))?\))re");
  std::map<std::string, CfgParam> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
    out[(*it)[1]] = CfgParam{(*it)[2], (*it)[3], (*it)[4], (*it)[5]};
  }
  return out;
}

// Test-side table of the struct's members by cfg name (the mirror under test).
std::map<std::string, bool AdaptiveFusionOptions::*> bools() {
  return {{"enable_adaptive_weights", &AdaptiveFusionOptions::enable_adaptive_weights},
          {"enable_innovation_gate", &AdaptiveFusionOptions::enable_innovation_gate},
          {"adapt_gamma", &AdaptiveFusionOptions::adapt_gamma},
          {"enable_robust_loss", &AdaptiveFusionOptions::enable_robust_loss},
          {"enable_unscented", &AdaptiveFusionOptions::enable_unscented},
          {"enable_mutual_information", &AdaptiveFusionOptions::enable_mutual_information},
          {"enable_complexity", &AdaptiveFusionOptions::enable_complexity},
          {"enable_health", &AdaptiveFusionOptions::enable_health},
          {"enable_fault_tolerance", &AdaptiveFusionOptions::enable_fault_tolerance}};
}
std::map<std::string, int AdaptiveFusionOptions::*> ints() {
  return {{"window_k", &AdaptiveFusionOptions::window_k},
          {"mi_window", &AdaptiveFusionOptions::mi_window},
          {"complexity_window", &AdaptiveFusionOptions::complexity_window},
          {"health_window", &AdaptiveFusionOptions::health_window},
          {"recovery_frames", &AdaptiveFusionOptions::recovery_frames},
          {"window_size", &AdaptiveFusionOptions::window_size},
          {"max_iterations", &AdaptiveFusionOptions::max_iterations},
          {"conservative_exit_frames", &AdaptiveFusionOptions::conservative_exit_frames},
          {"gate_max_consecutive", &AdaptiveFusionOptions::gate_max_consecutive}};
}
std::map<std::string, double AdaptiveFusionOptions::*> doubles() {
  using O = AdaptiveFusionOptions;
  return {{"alpha", &O::alpha}, {"temporal_prior", &O::temporal_prior},
          {"score_mahalanobis_gain", &O::score_mahalanobis_gain},
          {"score_entropy_gain", &O::score_entropy_gain},
          {"score_failure_gain", &O::score_failure_gain}, {"score_change_z", &O::score_change_z},
          {"score_glare_saturated_share", &O::score_glare_saturated_share},
          {"score_blur_min_variance", &O::score_blur_min_variance},
          {"min_weight", &O::min_weight}, {"max_weight", &O::max_weight},
          {"gamma", &O::gamma}, {"gamma_min", &O::gamma_min}, {"gamma_max", &O::gamma_max},
          {"lambda_robust", &O::lambda_robust}, {"ut_alpha", &O::ut_alpha},
          {"ut_beta", &O::ut_beta}, {"ut_kappa", &O::ut_kappa}, {"tau", &O::tau},
          {"mi_penalty", &O::mi_penalty}, {"mi_significance_z", &O::mi_significance_z},
          {"kappa", &O::kappa}, {"c0", &O::c0},
          {"max_inflation", &O::max_inflation}, {"lambda_1", &O::lambda_1},
          {"lambda_2", &O::lambda_2}, {"lambda_3", &O::lambda_3},
          {"degraded_threshold", &O::degraded_threshold},
          {"failed_threshold", &O::failed_threshold}, {"sensor_timeout", &O::sensor_timeout},
          {"degraded_inflation", &O::degraded_inflation},
          {"conservative_velocity_decay", &O::conservative_velocity_decay},
          {"reanchor_sigma", &O::reanchor_sigma}, {"degeneracy_threshold", &O::degeneracy_threshold},
          {"complexity_weight_feature", &O::complexity_weight_feature},
          {"complexity_weight_motion", &O::complexity_weight_motion},
          {"complexity_weight_illumination", &O::complexity_weight_illumination},
          {"complexity_weight_geometry", &O::complexity_weight_geometry},
          {"complexity_feature_reference", &O::complexity_feature_reference},
          {"complexity_illumination_std", &O::complexity_illumination_std},
          {"solver_time_budget", &O::solver_time_budget}};
}

bool mentions(const std::string& why, const std::string& name) {
  return why.find(name + "=") != std::string::npos;
}

}  // namespace

TEST(FusionAdaptiveOptions, DefaultsAreValid) {
  EXPECT_EQ(AdaptiveFusionOptions().validate(), "");
  EXPECT_TRUE(AdaptiveFusionOptions().anyAdaptive());
}

TEST(FusionAdaptiveOptions, MirrorsEveryCfgParameter) {
  const auto cfg = parseCfg();
  ASSERT_GE(cfg.size(), 40u) << "cfg/Fusion.cfg not found or not parsed";
  const auto b = bools();
  const auto i = ints();
  const auto d = doubles();
  EXPECT_EQ(cfg.size(), b.size() + i.size() + d.size()) << "struct and cfg differ in size";
  const AdaptiveFusionOptions def;
  for (const auto& kv : cfg) {
    const std::string& name = kv.first;
    const CfgParam& p = kv.second;
    SCOPED_TRACE(name);
    if (p.type == "bool_t") {
      ASSERT_TRUE(b.count(name));
      EXPECT_EQ(def.*(b.at(name)), p.def == "True");
      continue;
    }
    const double lo = std::stod(p.lo), hi = std::stod(p.hi), dv = std::stod(p.def);
    AdaptiveFusionOptions o;
    if (p.type == "int_t") {
      ASSERT_TRUE(i.count(name));
      int AdaptiveFusionOptions::*m = i.at(name);
      EXPECT_EQ(def.*m, static_cast<int>(dv));
      o.*m = static_cast<int>(lo);
      EXPECT_FALSE(mentions(o.validate(), name));
      o.*m = static_cast<int>(hi);
      EXPECT_FALSE(mentions(o.validate(), name));
      o.*m = static_cast<int>(lo) - 1;
      EXPECT_TRUE(mentions(o.validate(), name));
      o.*m = static_cast<int>(hi) + 1;
      EXPECT_TRUE(mentions(o.validate(), name));
      EXPECT_EQ(o.clamped().*m, static_cast<int>(hi));
    } else {
      ASSERT_TRUE(d.count(name));
      double AdaptiveFusionOptions::*m = d.at(name);
      EXPECT_DOUBLE_EQ(def.*m, dv);
      o.*m = lo;
      EXPECT_FALSE(mentions(o.validate(), name));
      o.*m = hi;
      EXPECT_FALSE(mentions(o.validate(), name));
      o.*m = lo - 1e-6 * std::max(1.0, std::abs(lo));
      EXPECT_TRUE(mentions(o.validate(), name));
      // (gamma_max and failed_threshold are then raised to their partners by clamped())
      if (name != "gamma_max" && name != "failed_threshold") {
        EXPECT_DOUBLE_EQ(o.clamped().*m, lo);
      }
      o.*m = hi + 1e-6 * std::max(1.0, std::abs(hi));
      EXPECT_TRUE(mentions(o.validate(), name));
      o.*m = std::numeric_limits<double>::quiet_NaN();
      EXPECT_TRUE(mentions(o.validate(), name));
      EXPECT_DOUBLE_EQ(o.clamped().*m, dv);  // NaN -> the default
    }
  }
}

TEST(FusionAdaptiveOptions, CrossChecksAndClamping) {
  AdaptiveFusionOptions o;
  o.gamma_min = 5.0;
  o.gamma_max = 4.0;
  EXPECT_NE(o.validate().find("gamma_min > gamma_max"), std::string::npos);
  o = AdaptiveFusionOptions();
  o.degraded_threshold = 6.0;
  EXPECT_NE(o.validate().find("degraded_threshold > failed_threshold"), std::string::npos);
  o.alpha = std::numeric_limits<double>::infinity();
  o.window_k = 0;
  EXPECT_NE(o.validate().find("; "), std::string::npos);  // several problems reported
  const AdaptiveFusionOptions c = o.clamped();
  EXPECT_EQ(c.validate(), "");
  EXPECT_DOUBLE_EQ(c.alpha, 1.0);  // inf is not finite -> default
  EXPECT_EQ(c.window_k, 1);
  EXPECT_DOUBLE_EQ(c.failed_threshold, 6.0);

  // Eq. 7's cue weights are normalised by their sum: all 0 is refused, and clamped() puts them
  // back at their defaults.
  o = AdaptiveFusionOptions();
  o.complexity_weight_feature = o.complexity_weight_motion = 0.0;
  o.complexity_weight_illumination = o.complexity_weight_geometry = 0.0;
  EXPECT_NE(o.validate().find("every complexity cue weight is 0"), std::string::npos);
  const AdaptiveFusionOptions w = o.clamped();
  EXPECT_EQ(w.validate(), "");
  EXPECT_DOUBLE_EQ(w.complexity_weight_geometry, AdaptiveFusionOptions().complexity_weight_geometry);
  o.complexity_weight_geometry = 0.1;  // one is enough
  EXPECT_EQ(o.validate(), "");
}

TEST(FusionAdaptiveOptions, StaticFusionSwitchesEverythingOff) {
  AdaptiveFusionOptions o;
  o.alpha = 3.0;
  const AdaptiveFusionOptions s = o.staticFusion();
  for (const auto& kv : bools()) EXPECT_FALSE(s.*(kv.second)) << kv.first;
  EXPECT_FALSE(s.anyAdaptive());
  EXPECT_DOUBLE_EQ(s.alpha, 3.0);  // numbers kept for the ablations
  EXPECT_EQ(s.validate(), "");
  AdaptiveFusionOptions one = s;
  one.enable_robust_loss = true;
  EXPECT_TRUE(one.anyAdaptive());
}
