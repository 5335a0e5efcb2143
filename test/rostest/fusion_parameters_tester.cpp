// loadFusionOptions (src/ros/fusion_parameters.cpp) against a parameter server: each rosparam
// reaches its field (a value unlike the default, so a misspelt name shows), the defaults load
// valid, and bad frames, rates, sources and estimator options are each reported.
#include "dynamic_fusion_slam/ros/fusion_parameters.h"

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <set>
#include <string>
#include <vector>

namespace {

using dynamic_fusion_slam::FusionNodeletOptions;
using dynamic_fusion_slam::loadFusionOptions;

TEST(FusionParameters, DefaultsLoadValid) {
  ros::NodeHandle pnh("~defaults");
  FusionNodeletOptions o;
  EXPECT_EQ(loadFusionOptions(pnh, o), "");
  EXPECT_EQ(o.map_frame, "map");
  EXPECT_EQ(o.estimator.name, "dead_reckoning");
}

TEST(FusionParameters, EveryParameterReachesItsOption) {
  ros::NodeHandle pnh("~all");
  pnh.setParam("map_frame", "world");
  pnh.setParam("odom_frame", "odom2");
  pnh.setParam("base_frame", "base_footprint");
  pnh.setParam("estimator", "sliding_window");
  pnh.setParam("dead_reckoning_source", "odometry");
  pnh.setParam("dead_reckoning_sensor", "wheels");
  pnh.setParam("init_samples", 77);
  pnh.setParam("imu_gyro_noise_density", 0.011);
  pnh.setParam("imu_accel_noise_density", 0.022);
  pnh.setParam("imu_gyro_random_walk", 3.3e-5);
  pnh.setParam("imu_accel_random_walk", 4.4e-4);
  pnh.setParam("use_imu", false);
  pnh.setParam("chain_span", 12.5);
  pnh.setParam("chain_max_step", 0.25);
  pnh.setParam("chain_max_degeneracy", 0.35);
  pnh.setParam("chain_lidar_drift", 0.002);
  pnh.setParam("chain_lidar_drift_rotation", 0.0004);
  pnh.setParam("chain_lidar_drift_per_sigma", 0.2);
  pnh.setParam("chain_lidar_drift_rotation_per_sigma", 0.05);
  pnh.setParam("chain_visual_drift", 0.02);
  pnh.setParam("chain_frames", true);
  pnh.setParam("chain_frame_anchor_scale", 0.5);
  pnh.setParam("anchor_uncertainty", false);
  pnh.setParam("odometry_covariance_scale", 2.5);
  pnh.setParam("fused_sensors", std::vector<std::string>{"lidar", "wheels"});
  pnh.setParam("odom_sensor_id", "wheels");
  pnh.setParam("use_odom_in", false);
  pnh.setParam("publish_tf", false);
  pnh.setParam("status_rate", 5.0);
  pnh.setParam("path_max_poses", 500);
  pnh.setParam("path_min_spacing", 0.2);
  pnh.setParam("trajectory_file", "/tmp/fusion_parameters_test.tum");

  FusionNodeletOptions o;
  EXPECT_EQ(loadFusionOptions(pnh, o), "");
  EXPECT_EQ(o.map_frame, "world");
  EXPECT_EQ(o.odom_frame, "odom2");
  EXPECT_EQ(o.base_frame, "base_footprint");
  EXPECT_EQ(o.estimator.name, "sliding_window");
  EXPECT_EQ(o.estimator.dead_reckoning.source, dynamic_fusion_slam::core::DeadReckoningOptions::Source::Odometry);
  EXPECT_EQ(o.estimator.dead_reckoning.odometry_sensor, "wheels");
  EXPECT_EQ(o.estimator.dead_reckoning.init_samples, 77);
  const auto& sw = o.estimator.sliding_window;
  EXPECT_EQ(sw.init_samples, 77);
  EXPECT_DOUBLE_EQ(sw.imu.gyro_noise_density, 0.011);
  EXPECT_DOUBLE_EQ(sw.imu.accel_noise_density, 0.022);
  EXPECT_DOUBLE_EQ(sw.imu.gyro_random_walk, 3.3e-5);
  EXPECT_DOUBLE_EQ(sw.imu.accel_random_walk, 4.4e-4);
  EXPECT_FALSE(sw.use_imu);
  EXPECT_DOUBLE_EQ(sw.chain.span, 12.5);
  EXPECT_DOUBLE_EQ(sw.chain.max_step, 0.25);
  EXPECT_DOUBLE_EQ(sw.chain.max_degeneracy, 0.35);
  EXPECT_DOUBLE_EQ(sw.chain.lidar_drift_translation, 0.002);
  EXPECT_DOUBLE_EQ(sw.chain.lidar_drift_rotation, 0.0004);
  EXPECT_DOUBLE_EQ(sw.chain.lidar_drift_per_sigma, 0.2);
  EXPECT_DOUBLE_EQ(sw.chain.lidar_drift_rotation_per_sigma, 0.05);
  EXPECT_DOUBLE_EQ(sw.chain.visual_drift_translation, 0.02);
  EXPECT_TRUE(sw.chain.frames);
  EXPECT_DOUBLE_EQ(sw.chain.frame_anchor_scale, 0.5);
  EXPECT_FALSE(sw.anchor_uncertainty);
  EXPECT_DOUBLE_EQ(sw.odometry_covariance_scale, 2.5);
  EXPECT_EQ(sw.sensors, (std::set<std::string>{"lidar", "wheels"}));
  EXPECT_EQ(o.odom_sensor_id, "wheels");
  EXPECT_FALSE(o.use_odom_in);
  EXPECT_FALSE(o.publish_tf);
  EXPECT_DOUBLE_EQ(o.status_rate, 5.0);
  EXPECT_EQ(o.path_max_poses, 500);
  EXPECT_DOUBLE_EQ(o.path_min_spacing, 0.2);
  EXPECT_EQ(o.trajectory_file, "/tmp/fusion_parameters_test.tum");
}

TEST(FusionParameters, BadValuesAreEachReported) {
  ros::NodeHandle pnh("~bad");
  pnh.setParam("map_frame", "/map");
  pnh.setParam("odom_frame", "base_link");  // equals base_frame
  pnh.setParam("dead_reckoning_source", "gps");
  pnh.setParam("status_rate", 0.0);
  pnh.setParam("path_max_poses", 1);
  pnh.setParam("path_min_spacing", -1.0);
  pnh.setParam("estimator", "kalman");
  FusionNodeletOptions o;
  const std::string e = loadFusionOptions(pnh, o);
  for (const char* k : {"frame '/map'", "frames must differ", "dead_reckoning_source 'gps'", "status_rate",
                        "path_max_poses", "path_min_spacing", "kalman"}) {
    EXPECT_NE(e.find(k), std::string::npos) << "'" << k << "' not reported in: " << e;
  }
}

TEST(FusionParameters, BadEstimatorOptionsAreReported) {
  ros::NodeHandle pnh("~bad_estimator");
  pnh.setParam("estimator", "sliding_window");
  pnh.setParam("imu_accel_noise_density", -1.0);
  pnh.setParam("chain_span", -3.0);
  FusionNodeletOptions o;
  const std::string e = loadFusionOptions(pnh, o);
  EXPECT_NE(e.find("accel_noise_density"), std::string::npos) << e;
  EXPECT_NE(e.find("span"), std::string::npos) << e;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fusion_parameters_tester");
  ros::NodeHandle nh;  // starts the node's connection to the master before the tests
  return RUN_ALL_TESTS();
}
