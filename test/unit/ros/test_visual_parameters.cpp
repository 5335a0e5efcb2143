// The visual nodelet's parameters: validation of the static options, cleaning of a
// reconfigure request (odd sizes, ordered pairs) and its copy into the core options, whose
// defaults match the core's (so the .cfg defaults change nothing).
#include "dynamic_fusion_slam/ros/visual_parameters.h"

#include <gtest/gtest.h>

namespace dfs = dynamic_fusion_slam;

namespace {

TEST(VisualParameters, DefaultsAreValidAndBadValuesAreNamed) {
  dfs::VisualNodeletOptions o;
  o.sensor_id = "stereo";
  EXPECT_EQ(o.validate(), "");
  dfs::VisualNodeletOptions b = o;
  b.queue_size = 0;
  b.base_frame = "/base_link";
  b.sensor_id = "";
  b.min_depth = 5.0;
  b.max_depth = 1.0;
  b.expected_rate = -1.0;
  const std::string err = b.validate();
  for (const char* k : {"queue_size", "base_frame", "sensor_id", "min_depth", "expected_rate"})
    EXPECT_NE(err.find(k), std::string::npos) << k << " not reported in: " << err;
  dfs::VisualNodeletOptions c = o;
  c.camera_frame = "base_link";
  EXPECT_NE(c.validate(), "");
}

TEST(VisualParameters, ConfigDefaultsEqualTheCoreDefaults) {
  dfs::VisualConfig cfg = dfs::VisualConfig::__getDefault__();
  dfs::cleanVisualConfig(cfg);
  const dynamic_fusion_slam::core::visual::VisualOdometryOptions core_defaults;
  dynamic_fusion_slam::core::visual::VisualOdometryOptions o;
  o.frame_to_frame = !o.frame_to_frame;  // overwritten by the config
  dfs::applyVisualConfig(cfg, o);
  EXPECT_EQ(o.validate(), "");
  EXPECT_EQ(o.tracker.klt_window, core_defaults.tracker.klt_window);
  EXPECT_EQ(o.tracker.grid_rows, core_defaults.tracker.grid_rows);
  EXPECT_EQ(o.stereo.block_size, core_defaults.stereo.block_size);
  EXPECT_DOUBLE_EQ(o.stereo.max_depth_m, core_defaults.stereo.max_depth_m);
  EXPECT_DOUBLE_EQ(o.motion.ransac_threshold_px, core_defaults.motion.ransac_threshold_px);
  EXPECT_DOUBLE_EQ(o.motion.max_condition, core_defaults.motion.max_condition);
  EXPECT_DOUBLE_EQ(o.motion.weak_direction_weight, core_defaults.motion.weak_direction_weight);
  EXPECT_EQ(o.straight_edge.enabled, core_defaults.straight_edge.enabled);
  EXPECT_DOUBLE_EQ(o.straight_edge.min_contrast, core_defaults.straight_edge.min_contrast);
  EXPECT_DOUBLE_EQ(o.straight_edge.min_t, core_defaults.straight_edge.min_t);
  EXPECT_DOUBLE_EQ(o.straight_edge.min_side_t, core_defaults.straight_edge.min_side_t);
  EXPECT_EQ(o.keyframe.min_landmarks, core_defaults.keyframe.min_landmarks);
  EXPECT_EQ(o.frame_to_frame, core_defaults.frame_to_frame);
  EXPECT_DOUBLE_EQ(o.max_stereo_offset_s, core_defaults.max_stereo_offset_s);
  EXPECT_DOUBLE_EQ(o.covariance_scale_translation, core_defaults.covariance_scale_translation);
  EXPECT_DOUBLE_EQ(o.covariance_scale_rotation, core_defaults.covariance_scale_rotation);
}

TEST(VisualParameters, CleaningMakesSizesOddAndPairsOrdered) {
  dfs::VisualConfig cfg = dfs::VisualConfig::__getDefault__();
  cfg.klt_window = 20;
  cfg.block_size = 8;
  cfg.fast_threshold = 6;
  cfg.min_fast_threshold = 9;
  cfg.min_depth_m = 4.0;
  cfg.max_depth_m = 2.0;
  cfg.min_keyframe_landmarks = 100;
  cfg.min_landmarks = 40;
  dfs::cleanVisualConfig(cfg);
  EXPECT_EQ(cfg.klt_window, 21);
  EXPECT_EQ(cfg.block_size, 9);
  EXPECT_LE(cfg.min_fast_threshold, cfg.fast_threshold);
  EXPECT_GT(cfg.max_depth_m, cfg.min_depth_m);
  EXPECT_LE(cfg.min_keyframe_landmarks, cfg.min_landmarks);
  dynamic_fusion_slam::core::visual::VisualOdometryOptions o;
  dfs::applyVisualConfig(cfg, o);
  EXPECT_EQ(o.validate(), "");
}

}  // namespace
