// The LiDAR nodelet's parameters: defaults valid, every bad static parameter reported,
// reconfigure requests cleaned (min < max, gates ordered, thresholds ordered) and the cleaned
// tunables accepted by the core's validate(); static parameters reach the core options.
#include "dynamic_fusion_slam/ros/lidar_parameters.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam;

TEST(LidarParameters, DefaultsAreValid) {
  LidarNodeletOptions o;
  EXPECT_EQ(o.validate(), "");
  core::lidar::LidarOdometryOptions lo;
  applyLidarStatic(o, lo);
  EXPECT_EQ(lo.validate(), "");
  EXPECT_EQ(lo.sensor_id, "lidar");
  EXPECT_EQ(lo.preprocess.num_rings, 16);
}

TEST(LidarParameters, EveryBadStaticParameterIsReported) {
  LidarNodeletOptions o;
  o.base_frame = "/base_link";
  o.lidar_frame = "my lidar";  // a space
  o.sensor_id = "";
  o.num_rings = 0;
  o.vertical_fov_min_deg = 10.0;
  o.vertical_fov_max_deg = -10.0;
  o.sweep_period = 0.0;
  o.queue_size = 0;
  o.expected_rate = std::nan("");
  o.rate_tolerance = 1.5;
  const std::string e = o.validate();
  for (const char* k : {"base_frame", "lidar_frame", "sensor_id", "num_rings", "vertical_fov", "sweep_period",
                        "queue_size", "expected_rate", "rate_tolerance"}) {
    EXPECT_NE(e.find(k), std::string::npos) << k << " not reported in: " << e;
  }
  LidarNodeletOptions same;
  same.lidar_frame = "base_link";
  EXPECT_NE(same.validate().find("lidar_frame equals base_frame"), std::string::npos);
}

TEST(LidarParameters, ReconfigureIsCleanedAndAcceptedByTheCore) {
  LidarConfig c = LidarConfig::__getDefault__();
  core::lidar::LidarOdometryOptions lo;
  applyLidarConfig(c, lo);
  EXPECT_EQ(lo.validate(), "") << "the cfg defaults must be valid core options";
  // Inconsistent request: min > max range, final gates wider than the initial ones, plane
  // threshold above edge threshold, well ratio below the degenerate ratio.
  c.min_range = 5.0;
  c.max_range = 2.0;
  c.initial_correspondence_distance = 0.5;
  c.max_correspondence_distance = 2.0;
  c.initial_point_to_plane = 0.1;
  c.max_point_to_plane = 0.3;
  c.plane_threshold = 0.5;
  c.edge_threshold = 0.2;
  c.degenerate_ratio = 0.1;
  c.well_ratio = 0.05;
  cleanLidarConfig(c);
  EXPECT_GT(c.max_range, c.min_range);
  EXPECT_GE(c.initial_correspondence_distance, c.max_correspondence_distance);
  EXPECT_GE(c.initial_point_to_plane, c.max_point_to_plane);
  EXPECT_LT(c.plane_threshold, c.edge_threshold);
  EXPECT_GT(c.well_ratio, c.degenerate_ratio);
  applyLidarConfig(c, lo);
  EXPECT_EQ(lo.validate(), "");
  EXPECT_DOUBLE_EQ(lo.preprocess.min_range, 5.0);
  EXPECT_DOUBLE_EQ(lo.registration.max_correspondence_distance, 2.0);
  // The covariance calibration and the registration schedule are the core's defaults.
  const core::lidar::LidarOdometryOptions d;
  EXPECT_DOUBLE_EQ(lo.registration.degeneracy.variance_scale_translation, d.registration.degeneracy.variance_scale_translation);
  EXPECT_DOUBLE_EQ(lo.registration.degeneracy.variance_scale_rotation, d.registration.degeneracy.variance_scale_rotation);
  EXPECT_DOUBLE_EQ(lo.registration.degeneracy.floor_translation_sigma, d.registration.degeneracy.floor_translation_sigma);
  EXPECT_DOUBLE_EQ(lo.registration.degeneracy.floor_rotation_sigma, d.registration.degeneracy.floor_rotation_sigma);
  EXPECT_DOUBLE_EQ(lo.registration.degeneracy.partial_variance_exponent, d.registration.degeneracy.partial_variance_exponent);
  EXPECT_DOUBLE_EQ(lo.deskew_accel_gain, d.deskew_accel_gain);
  EXPECT_EQ(lo.imu_velocity_guess, d.imu_velocity_guess);
  EXPECT_EQ(lo.fine_start_with_guess, d.fine_start_with_guess);
  EXPECT_DOUBLE_EQ(LidarConfig::__getDefault__().max_bridged_gap, d.max_bridged_gap);
  EXPECT_DOUBLE_EQ(lo.max_bridged_gap, c.max_bridged_gap);
  EXPECT_DOUBLE_EQ(LidarConfig::__getDefault__().gap_min_inlier_fraction, d.gap_min_inlier_fraction);
  EXPECT_DOUBLE_EQ(lo.gap_min_inlier_fraction, c.gap_min_inlier_fraction);
  EXPECT_DOUBLE_EQ(lo.fine_start_min_inlier_fraction, d.fine_start_min_inlier_fraction);
}
