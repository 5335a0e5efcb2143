#include "dynamic_fusion_slam/ros/visual_parameters.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {

namespace {
bool badFrame(const std::string& f) { return f.empty() || f[0] == '/' || f.find(' ') != std::string::npos; }
int odd(int v) { return v % 2 == 0 ? v + 1 : v; }
}  // namespace

std::string VisualNodeletOptions::validate() const {
  std::ostringstream err;
  if (queue_size < 1 || queue_size > 1000) err << "queue_size must be in [1, 1000]; ";
  if (badFrame(base_frame)) err << "base_frame '" << base_frame << "' must be non-empty without '/'; ";
  if (!camera_frame.empty() && badFrame(camera_frame)) err << "camera_frame '" << camera_frame << "' invalid; ";
  if (!camera_frame.empty() && camera_frame == base_frame) err << "camera_frame equals base_frame; ";
  if (sensor_id.empty()) err << "sensor_id must not be empty; ";
  if (!(tf_timeout >= 0.0 && tf_timeout <= 10.0)) err << "tf_timeout must be in [0, 10] s; ";
  if (!(min_depth > 0.0 && max_depth > min_depth && std::isfinite(max_depth)))
    err << "need 0 < min_depth < max_depth; ";
  if (!(expected_rate > 0.0 && expected_rate <= 1000.0)) err << "expected_rate must be in (0, 1000] Hz; ";
  if (!(rate_tolerance > 0.0 && rate_tolerance < 1.0)) err << "rate_tolerance must be in (0, 1); ";
  if (!(warn_throttle >= 0.0)) err << "warn_throttle must be >= 0; ";
  return err.str();
}

std::string loadVisualOptions(const ros::NodeHandle& pnh, VisualNodeletOptions& o) {
  std::ostringstream err;
  std::string mode = "stereo", sync = "exact";
  pnh.param("mode", mode, mode);
  pnh.param("sync", sync, sync);
  if (mode == "stereo") o.mode = VisualNodeletOptions::Mode::Stereo;
  else if (mode == "rgbd") o.mode = VisualNodeletOptions::Mode::Rgbd;
  else err << "mode '" << mode << "' is not stereo or rgbd; ";
  if (sync == "exact") o.sync = VisualNodeletOptions::Sync::Exact;
  else if (sync == "approximate") o.sync = VisualNodeletOptions::Sync::Approximate;
  else err << "sync '" << sync << "' is not exact or approximate; ";
  pnh.param("queue_size", o.queue_size, o.queue_size);
  pnh.param("base_frame", o.base_frame, o.base_frame);
  pnh.param("camera_frame", o.camera_frame, o.camera_frame);
  o.sensor_id = o.mode == VisualNodeletOptions::Mode::Rgbd ? "rgbd" : "stereo";
  pnh.param("sensor_id", o.sensor_id, o.sensor_id);
  pnh.param("tf_timeout", o.tf_timeout, o.tf_timeout);
  pnh.param("min_depth", o.min_depth, o.min_depth);
  pnh.param("max_depth", o.max_depth, o.max_depth);
  pnh.param("publish_invalid", o.publish_invalid, o.publish_invalid);
  pnh.param("expected_rate", o.expected_rate, o.expected_rate);
  pnh.param("rate_tolerance", o.rate_tolerance, o.rate_tolerance);
  pnh.param("warn_throttle", o.warn_throttle, o.warn_throttle);
  err << o.validate();
  return err.str();
}

void cleanVisualConfig(dynamic_fusion_slam::VisualConfig& c) {
  c.klt_window = odd(c.klt_window);
  c.block_size = odd(c.block_size);
  if (c.min_fast_threshold > c.fast_threshold) c.min_fast_threshold = c.fast_threshold;
  if (c.min_depth_m >= c.max_depth_m) c.max_depth_m = c.min_depth_m * 2.0;
  if (c.min_keyframe_landmarks > c.min_landmarks) c.min_keyframe_landmarks = c.min_landmarks;
}

void applyVisualConfig(const dynamic_fusion_slam::VisualConfig& c,
                       core::visual::VisualOdometryOptions& o) {
  o.tracker.grid_rows = c.grid_rows;
  o.tracker.grid_cols = c.grid_cols;
  o.tracker.max_per_cell = c.max_per_cell;
  o.tracker.fast_threshold = c.fast_threshold;
  o.tracker.min_fast_threshold = c.min_fast_threshold;
  o.tracker.min_distance_px = c.min_distance_px;
  o.tracker.klt_window = c.klt_window;
  o.tracker.klt_levels = c.klt_levels;
  o.tracker.fb_threshold_px = c.fb_threshold_px;
  o.stereo.block_size = c.block_size;
  o.stereo.search_range_px = c.search_range_px;
  o.stereo.min_block_score = c.min_block_score;
  o.stereo.min_disparity_px = c.min_disparity_px;
  o.stereo.min_parallax_deg = c.min_parallax_deg;
  o.stereo.min_depth_m = c.min_depth_m;
  o.stereo.max_depth_m = c.max_depth_m;
  o.stereo.disparity_sigma_px = c.disparity_sigma_px;
  o.stereo.rgbd_depth_sigma_coeff = c.rgbd_depth_sigma_coeff;
  o.motion.ransac_threshold_px = c.ransac_threshold_px;
  o.motion.ransac_iterations = c.ransac_iterations;
  o.motion.reprojection_threshold_px = c.reprojection_threshold_px;
  o.motion.huber_delta_px = c.huber_delta_px;
  o.motion.min_pixel_sigma = c.min_pixel_sigma;
  o.motion.min_inliers = c.min_inliers;
  o.motion.min_inlier_ratio = c.min_inlier_ratio;
  o.motion.min_inlier_coverage = c.min_inlier_coverage;
  o.motion.max_condition = c.max_condition;
  o.motion.weak_direction_weight = c.weak_direction_weight;
  o.straight_edge.enabled = c.straight_edge_weights;
  o.straight_edge.min_contrast = c.straight_edge_min_contrast;
  o.straight_edge.min_t = c.straight_edge_min_t;
  o.straight_edge.min_side_t = c.straight_edge_min_side_t;
  o.max_speed_mps = c.max_speed_mps;
  o.max_rotation_rate = c.max_rotation_rate;
  o.covariance_scale_translation = c.covariance_scale_translation;
  o.covariance_scale_rotation = c.covariance_scale_rotation;
  o.keyframe.min_parallax_px = c.min_parallax_px;
  o.keyframe.min_tracked_share = c.min_tracked_share;
  o.keyframe.min_landmarks = c.min_landmarks;
  o.keyframe.max_interval_s = c.max_interval_s;
  o.min_keyframe_landmarks = c.min_keyframe_landmarks;
  o.frame_to_frame = c.frame_to_frame;
  o.reject_frozen = c.reject_frozen;
  o.max_dropped_frames = c.max_dropped_frames;
  o.max_stereo_offset_s = c.max_stereo_offset_s;
}

}  // namespace dynamic_fusion_slam
