#include "dynamic_fusion_slam/ros/fusion_parameters.h"

#include <sstream>

namespace dynamic_fusion_slam {

std::string loadFusionOptions(const ros::NodeHandle& pnh, FusionNodeletOptions& o) {
  std::ostringstream err;
  pnh.param("map_frame", o.map_frame, o.map_frame);
  pnh.param("odom_frame", o.odom_frame, o.odom_frame);
  pnh.param("base_frame", o.base_frame, o.base_frame);
  pnh.param("estimator", o.estimator.name, o.estimator.name);
  std::string source = "imu_odometry";
  pnh.param("dead_reckoning_source", source, source);
  if (!core::parseDeadReckoningSource(source, o.estimator.dead_reckoning.source)) {
    err << "dead_reckoning_source '" << source << "' is not imu, odometry or imu_odometry; ";
  }
  pnh.param("dead_reckoning_sensor", o.estimator.dead_reckoning.odometry_sensor,
            o.estimator.dead_reckoning.odometry_sensor);
  pnh.param("init_samples", o.estimator.dead_reckoning.init_samples, o.estimator.dead_reckoning.init_samples);
  core::SlidingWindowOptions& sw = o.estimator.sliding_window;
  sw.init_samples = o.estimator.dead_reckoning.init_samples;
  pnh.param("imu_gyro_noise_density", sw.imu.gyro_noise_density, sw.imu.gyro_noise_density);
  pnh.param("imu_accel_noise_density", sw.imu.accel_noise_density, sw.imu.accel_noise_density);
  pnh.param("imu_gyro_random_walk", sw.imu.gyro_random_walk, sw.imu.gyro_random_walk);
  pnh.param("imu_accel_random_walk", sw.imu.accel_random_walk, sw.imu.accel_random_walk);
  pnh.param("use_imu", sw.use_imu, sw.use_imu);
  pnh.param("chain_span", sw.chain.span, sw.chain.span);
  pnh.param("chain_max_step", sw.chain.max_step, sw.chain.max_step);
  pnh.param("chain_max_degeneracy", sw.chain.max_degeneracy, sw.chain.max_degeneracy);
  pnh.param("chain_lidar_drift", sw.chain.lidar_drift_translation, sw.chain.lidar_drift_translation);
  pnh.param("chain_lidar_drift_rotation", sw.chain.lidar_drift_rotation, sw.chain.lidar_drift_rotation);
  pnh.param("chain_lidar_drift_per_sigma", sw.chain.lidar_drift_per_sigma, sw.chain.lidar_drift_per_sigma);
  pnh.param("chain_lidar_drift_rotation_per_sigma", sw.chain.lidar_drift_rotation_per_sigma,
            sw.chain.lidar_drift_rotation_per_sigma);
  pnh.param("chain_visual_drift", sw.chain.visual_drift_translation, sw.chain.visual_drift_translation);
  pnh.param("chain_frames", sw.chain.frames, sw.chain.frames);
  pnh.param("chain_frame_anchor_scale", sw.chain.frame_anchor_scale, sw.chain.frame_anchor_scale);
  pnh.param("anchor_uncertainty", sw.anchor_uncertainty, sw.anchor_uncertainty);
  pnh.param("odometry_covariance_scale", sw.odometry_covariance_scale, sw.odometry_covariance_scale);
  std::vector<std::string> fused;
  pnh.param("fused_sensors", fused, fused);
  sw.sensors = std::set<std::string>(fused.begin(), fused.end());
  pnh.param("odom_sensor_id", o.odom_sensor_id, o.odom_sensor_id);
  pnh.param("use_odom_in", o.use_odom_in, o.use_odom_in);
  pnh.param("publish_tf", o.publish_tf, o.publish_tf);
  pnh.param("status_rate", o.status_rate, o.status_rate);
  pnh.param("path_max_poses", o.path_max_poses, o.path_max_poses);
  pnh.param("path_min_spacing", o.path_min_spacing, o.path_min_spacing);
  pnh.param("trajectory_file", o.trajectory_file, o.trajectory_file);

  for (const std::string* f : {&o.map_frame, &o.odom_frame, &o.base_frame}) {
    if (f->empty() || (*f)[0] == '/') err << "frame '" << *f << "' must be non-empty without '/'; ";
  }
  if (o.map_frame == o.odom_frame || o.odom_frame == o.base_frame) err << "frames must differ; ";
  if (!(o.status_rate > 0.0 && o.status_rate <= 100.0)) err << "status_rate must be in (0, 100]; ";
  if (o.path_max_poses < 2) err << "path_max_poses must be >= 2; ";
  if (!(o.path_min_spacing >= 0.0)) err << "path_min_spacing must be >= 0; ";
  err << o.estimator.validate();
  return err.str();
}

core::AdaptiveFusionOptions adaptiveFromConfig(const dynamic_fusion_slam::FusionConfig& c) {
  core::AdaptiveFusionOptions o;
  o.enable_adaptive_weights = c.enable_adaptive_weights;
  o.alpha = c.alpha;
  o.window_k = c.window_k;
  o.temporal_prior = c.temporal_prior;
  o.score_mahalanobis_gain = c.score_mahalanobis_gain;
  o.score_entropy_gain = c.score_entropy_gain;
  o.score_failure_gain = c.score_failure_gain;
  o.score_change_z = c.score_change_z;
  o.score_glare_saturated_share = c.score_glare_saturated_share;
  o.score_blur_min_variance = c.score_blur_min_variance;
  o.min_weight = c.min_weight;
  o.max_weight = c.max_weight;
  o.enable_innovation_gate = c.enable_innovation_gate;
  o.gamma = c.gamma;
  o.adapt_gamma = c.adapt_gamma;
  o.gamma_min = c.gamma_min;
  o.gamma_max = c.gamma_max;
  o.gate_max_consecutive = c.gate_max_consecutive;
  o.enable_robust_loss = c.enable_robust_loss;
  o.lambda_robust = c.lambda_robust;
  o.enable_unscented = c.enable_unscented;
  o.ut_alpha = c.ut_alpha;
  o.ut_beta = c.ut_beta;
  o.ut_kappa = c.ut_kappa;
  o.enable_mutual_information = c.enable_mutual_information;
  o.tau = c.tau;
  o.mi_window = c.mi_window;
  o.mi_penalty = c.mi_penalty;
  o.mi_significance_z = c.mi_significance_z;
  o.enable_complexity = c.enable_complexity;
  o.kappa = c.kappa;
  o.c0 = c.c0;
  o.complexity_window = c.complexity_window;
  o.max_inflation = c.max_inflation;
  o.complexity_weight_feature = c.complexity_weight_feature;
  o.complexity_weight_motion = c.complexity_weight_motion;
  o.complexity_weight_illumination = c.complexity_weight_illumination;
  o.complexity_weight_geometry = c.complexity_weight_geometry;
  o.complexity_feature_reference = c.complexity_feature_reference;
  o.complexity_illumination_std = c.complexity_illumination_std;
  o.enable_health = c.enable_health;
  o.lambda_1 = c.lambda_1;
  o.lambda_2 = c.lambda_2;
  o.lambda_3 = c.lambda_3;
  o.health_window = c.health_window;
  o.degraded_threshold = c.degraded_threshold;
  o.failed_threshold = c.failed_threshold;
  o.sensor_timeout = c.sensor_timeout;
  o.recovery_frames = c.recovery_frames;
  o.enable_fault_tolerance = c.enable_fault_tolerance;
  o.degraded_inflation = c.degraded_inflation;
  o.conservative_velocity_decay = c.conservative_velocity_decay;
  o.reanchor_sigma = c.reanchor_sigma;
  o.degeneracy_threshold = c.degeneracy_threshold;
  o.conservative_exit_frames = c.conservative_exit_frames;
  o.window_size = c.window_size;
  o.solver_time_budget = c.solver_time_budget;
  o.max_iterations = c.max_iterations;
  return o.clamped();
}

}  // namespace dynamic_fusion_slam
