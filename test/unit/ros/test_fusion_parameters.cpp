// The fusion nodelet's reconfigure mapping (adaptiveFromConfig, src/ros/fusion_parameters.cpp):
// the cfg defaults give valid core options, and each tunable reaches its field (values unlike
// the defaults, so a field left out or crossed with another shows). loadFusionOptions needs a
// parameter server: its test is the rostest fusion_parameters.
#include "dynamic_fusion_slam/ros/fusion_parameters.h"

#include <gtest/gtest.h>

using namespace dynamic_fusion_slam;

TEST(FusionParameters, CfgDefaultsGiveValidOptions) {
  const FusionConfig c = FusionConfig::__getDefault__();
  const core::AdaptiveFusionOptions o = adaptiveFromConfig(c);
  EXPECT_EQ(o.validate(), "");
  EXPECT_DOUBLE_EQ(o.alpha, c.alpha);
  EXPECT_EQ(o.window_size, c.window_size);
}

TEST(FusionParameters, EveryTunableReachesItsField) {
  FusionConfig c = FusionConfig::__getDefault__();
  c.enable_adaptive_weights = !c.enable_adaptive_weights;
  c.alpha = 2.5;
  c.window_k = 17;
  c.temporal_prior = 0.45;
  c.score_mahalanobis_gain = 1.7;
  c.score_entropy_gain = 0.6;
  c.score_failure_gain = 7.5;
  c.score_change_z = 2.5;
  c.score_glare_saturated_share = 0.25;
  c.score_blur_min_variance = 45.0;
  c.min_weight = 0.05;
  c.max_weight = 3.0;
  c.enable_innovation_gate = !c.enable_innovation_gate;
  c.gamma = 4.5;
  c.adapt_gamma = !c.adapt_gamma;
  c.gamma_min = 2.5;
  c.gamma_max = 8.0;
  c.gate_max_consecutive = 9;
  c.enable_robust_loss = !c.enable_robust_loss;
  c.lambda_robust = 0.9;
  c.enable_unscented = !c.enable_unscented;
  c.ut_alpha = 0.5;
  c.ut_beta = 1.5;
  c.ut_kappa = 1.0;
  c.enable_mutual_information = !c.enable_mutual_information;
  c.tau = 0.15;
  c.mi_window = 44;
  c.mi_penalty = 3.5;
  c.mi_significance_z = 2.5;
  c.enable_complexity = !c.enable_complexity;
  c.kappa = 7.0;
  c.c0 = 0.6;
  c.complexity_window = 33;
  c.max_inflation = 6.0;
  c.complexity_weight_feature = 0.4;
  c.complexity_weight_motion = 0.3;
  c.complexity_weight_illumination = 0.2;
  c.complexity_weight_geometry = 0.1;
  c.complexity_feature_reference = 200.0;
  c.complexity_illumination_std = 40.0;
  c.enable_health = !c.enable_health;
  c.lambda_1 = 1.5;
  c.lambda_2 = 2.5;
  c.lambda_3 = 0.75;
  c.health_window = 25;
  c.degraded_threshold = 2.5;
  c.failed_threshold = 6.5;
  c.sensor_timeout = 0.8;
  c.recovery_frames = 7;
  c.enable_fault_tolerance = !c.enable_fault_tolerance;
  c.degraded_inflation = 5.0;
  c.conservative_velocity_decay = 0.4;
  c.reanchor_sigma = 4.0;
  c.degeneracy_threshold = 0.6;
  c.conservative_exit_frames = 4;
  c.window_size = 14;
  c.solver_time_budget = 0.03;
  c.max_iterations = 12;
  const FusionConfig d = FusionConfig::__getDefault__();
  const core::AdaptiveFusionOptions o = adaptiveFromConfig(c);
  EXPECT_EQ(o.validate(), "");
  EXPECT_EQ(o.enable_adaptive_weights, !d.enable_adaptive_weights);
  EXPECT_DOUBLE_EQ(o.alpha, 2.5);
  EXPECT_EQ(o.window_k, 17);
  EXPECT_DOUBLE_EQ(o.temporal_prior, 0.45);
  EXPECT_DOUBLE_EQ(o.score_mahalanobis_gain, 1.7);
  EXPECT_DOUBLE_EQ(o.score_entropy_gain, 0.6);
  EXPECT_DOUBLE_EQ(o.score_failure_gain, 7.5);
  EXPECT_DOUBLE_EQ(o.score_change_z, 2.5);
  EXPECT_DOUBLE_EQ(o.score_glare_saturated_share, 0.25);
  EXPECT_DOUBLE_EQ(o.score_blur_min_variance, 45.0);
  EXPECT_DOUBLE_EQ(o.min_weight, 0.05);
  EXPECT_DOUBLE_EQ(o.max_weight, 3.0);
  EXPECT_EQ(o.enable_innovation_gate, !d.enable_innovation_gate);
  EXPECT_DOUBLE_EQ(o.gamma, 4.5);
  EXPECT_EQ(o.adapt_gamma, !d.adapt_gamma);
  EXPECT_DOUBLE_EQ(o.gamma_min, 2.5);
  EXPECT_DOUBLE_EQ(o.gamma_max, 8.0);
  EXPECT_EQ(o.gate_max_consecutive, 9);
  EXPECT_EQ(o.enable_robust_loss, !d.enable_robust_loss);
  EXPECT_DOUBLE_EQ(o.lambda_robust, 0.9);
  EXPECT_EQ(o.enable_unscented, !d.enable_unscented);
  EXPECT_DOUBLE_EQ(o.ut_alpha, 0.5);
  EXPECT_DOUBLE_EQ(o.ut_beta, 1.5);
  EXPECT_DOUBLE_EQ(o.ut_kappa, 1.0);
  EXPECT_EQ(o.enable_mutual_information, !d.enable_mutual_information);
  EXPECT_DOUBLE_EQ(o.tau, 0.15);
  EXPECT_EQ(o.mi_window, 44);
  EXPECT_DOUBLE_EQ(o.mi_penalty, 3.5);
  EXPECT_DOUBLE_EQ(o.mi_significance_z, 2.5);
  EXPECT_EQ(o.enable_complexity, !d.enable_complexity);
  EXPECT_DOUBLE_EQ(o.kappa, 7.0);
  EXPECT_DOUBLE_EQ(o.c0, 0.6);
  EXPECT_EQ(o.complexity_window, 33);
  EXPECT_DOUBLE_EQ(o.max_inflation, 6.0);
  EXPECT_DOUBLE_EQ(o.complexity_weight_feature, 0.4);
  EXPECT_DOUBLE_EQ(o.complexity_weight_motion, 0.3);
  EXPECT_DOUBLE_EQ(o.complexity_weight_illumination, 0.2);
  EXPECT_DOUBLE_EQ(o.complexity_weight_geometry, 0.1);
  EXPECT_DOUBLE_EQ(o.complexity_feature_reference, 200.0);
  EXPECT_DOUBLE_EQ(o.complexity_illumination_std, 40.0);
  EXPECT_EQ(o.enable_health, !d.enable_health);
  EXPECT_DOUBLE_EQ(o.lambda_1, 1.5);
  EXPECT_DOUBLE_EQ(o.lambda_2, 2.5);
  EXPECT_DOUBLE_EQ(o.lambda_3, 0.75);
  EXPECT_EQ(o.health_window, 25);
  EXPECT_DOUBLE_EQ(o.degraded_threshold, 2.5);
  EXPECT_DOUBLE_EQ(o.failed_threshold, 6.5);
  EXPECT_DOUBLE_EQ(o.sensor_timeout, 0.8);
  EXPECT_EQ(o.recovery_frames, 7);
  EXPECT_EQ(o.enable_fault_tolerance, !d.enable_fault_tolerance);
  EXPECT_DOUBLE_EQ(o.degraded_inflation, 5.0);
  EXPECT_DOUBLE_EQ(o.conservative_velocity_decay, 0.4);
  EXPECT_DOUBLE_EQ(o.reanchor_sigma, 4.0);
  EXPECT_DOUBLE_EQ(o.degeneracy_threshold, 0.6);
  EXPECT_EQ(o.conservative_exit_frames, 4);
  EXPECT_EQ(o.window_size, 14);
  EXPECT_DOUBLE_EQ(o.solver_time_budget, 0.03);
  EXPECT_EQ(o.max_iterations, 12);
}

TEST(FusionParameters, InconsistentRequestIsCleaned) {
  FusionConfig c = FusionConfig::__getDefault__();
  c.gamma_min = 8.0;  // above gamma_max
  c.gamma_max = 3.0;
  c.degraded_threshold = 6.0;  // above failed_threshold
  c.failed_threshold = 2.0;
  const core::AdaptiveFusionOptions o = adaptiveFromConfig(c);
  EXPECT_EQ(o.validate(), "") << "adaptiveFromConfig must return options the core accepts";
  EXPECT_LE(o.gamma_min, o.gamma_max);
  EXPECT_LE(o.degraded_threshold, o.failed_threshold);
}
