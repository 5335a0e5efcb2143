#include "dynamic_fusion_slam/ros/lidar_parameters.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {

namespace {
bool badFrame(const std::string& f) {
  return f.empty() || f[0] == '/' || f.find(' ') != std::string::npos;
}
}  // namespace

std::string LidarNodeletOptions::validate() const {
  std::ostringstream err;
  if (badFrame(base_frame)) err << "base_frame '" << base_frame << "' must be non-empty without '/'; ";
  if (!lidar_frame.empty() && badFrame(lidar_frame)) err << "lidar_frame '" << lidar_frame << "' invalid; ";
  if (!lidar_frame.empty() && lidar_frame == base_frame) err << "lidar_frame equals base_frame; ";
  if (sensor_id.empty()) err << "sensor_id must not be empty; ";
  if (num_rings < 1 || num_rings > 512) err << "num_rings must be in [1, 512]; ";
  if (!(vertical_fov_min_deg >= -90.0 && vertical_fov_max_deg <= 90.0 &&
        vertical_fov_min_deg < vertical_fov_max_deg))
    err << "need -90 <= vertical_fov_min_deg < vertical_fov_max_deg <= 90; ";
  if (!(sweep_period > 0.0 && sweep_period <= 1.0)) err << "sweep_period must be in (0, 1] s; ";
  if (!(imu_buffer >= 0.2 && imu_buffer <= 30.0)) err << "imu_buffer must be in [0.2, 30] s; ";
  if (queue_size < 1 || queue_size > 100) err << "queue_size must be in [1, 100]; ";
  if (!(tf_timeout >= 0.0 && tf_timeout <= 10.0)) err << "tf_timeout must be in [0, 10] s; ";
  if (!(max_absurd_share > 0.0 && max_absurd_share <= 1.0)) err << "max_absurd_share must be in (0, 1]; ";
  if (!(expected_rate > 0.0 && expected_rate <= 1000.0)) err << "expected_rate must be in (0, 1000] Hz; ";
  if (!(rate_tolerance > 0.0 && rate_tolerance < 1.0)) err << "rate_tolerance must be in (0, 1); ";
  if (!(warn_throttle >= 0.0)) err << "warn_throttle must be >= 0; ";
  return err.str();
}

std::string loadLidarOptions(const ros::NodeHandle& pnh, LidarNodeletOptions& o) {
  pnh.param("base_frame", o.base_frame, o.base_frame);
  pnh.param("lidar_frame", o.lidar_frame, o.lidar_frame);
  pnh.param("sensor_id", o.sensor_id, o.sensor_id);
  pnh.param("num_rings", o.num_rings, o.num_rings);
  pnh.param("vertical_fov_min_deg", o.vertical_fov_min_deg, o.vertical_fov_min_deg);
  pnh.param("vertical_fov_max_deg", o.vertical_fov_max_deg, o.vertical_fov_max_deg);
  pnh.param("sweep_period", o.sweep_period, o.sweep_period);
  pnh.param("clockwise", o.clockwise, o.clockwise);
  pnh.param("use_imu", o.use_imu, o.use_imu);
  pnh.param("imu_buffer", o.imu_buffer, o.imu_buffer);
  pnh.param("queue_size", o.queue_size, o.queue_size);
  pnh.param("tf_timeout", o.tf_timeout, o.tf_timeout);
  pnh.param("max_absurd_share", o.max_absurd_share, o.max_absurd_share);
  pnh.param("expected_rate", o.expected_rate, o.expected_rate);
  pnh.param("rate_tolerance", o.rate_tolerance, o.rate_tolerance);
  pnh.param("warn_throttle", o.warn_throttle, o.warn_throttle);
  return o.validate();
}

void applyLidarStatic(const LidarNodeletOptions& in, core::lidar::LidarOdometryOptions& o) {
  o.sensor_id = in.sensor_id;
  o.preprocess.num_rings = in.num_rings;
  o.preprocess.vertical_fov_min_deg = in.vertical_fov_min_deg;
  o.preprocess.vertical_fov_max_deg = in.vertical_fov_max_deg;
  o.preprocess.sweep_period = in.sweep_period;
  o.preprocess.max_sweep_duration = 2.5 * in.sweep_period;
  o.preprocess.clockwise = in.clockwise;
}

void cleanLidarConfig(dynamic_fusion_slam::LidarConfig& c) {
  if (c.min_range >= c.max_range) c.max_range = std::max(c.min_range * 2.0, c.min_range + 1.0);
  c.initial_correspondence_distance =
      std::max(c.initial_correspondence_distance, c.max_correspondence_distance);
  c.initial_point_to_plane = std::max(c.initial_point_to_plane, c.max_point_to_plane);
  if (c.plane_threshold >= c.edge_threshold) c.plane_threshold = 0.5 * c.edge_threshold;
  if (c.well_ratio <= c.degenerate_ratio) c.well_ratio = std::min(0.99, 10.0 * c.degenerate_ratio);
}

void applyLidarConfig(const dynamic_fusion_slam::LidarConfig& c,
                      core::lidar::LidarOdometryOptions& o) {
  o.preprocess.min_range = c.min_range;
  o.preprocess.max_range = c.max_range;
  o.deskew = c.deskew;
  o.min_points = c.min_points;
  o.min_features = c.min_features;
  o.reject_frozen = c.reject_frozen;
  o.max_time_gap = c.max_time_gap;
  o.max_bridged_gap = c.max_bridged_gap;
  o.gap_min_inlier_fraction = c.gap_min_inlier_fraction;
  o.features.half_window = c.half_window;
  o.features.sectors_per_ring = c.sectors_per_ring;
  o.features.max_edges_per_sector = c.max_edges_per_sector;
  o.features.max_planes_per_sector = c.max_planes_per_sector;
  o.features.edge_threshold = c.edge_threshold;
  o.features.plane_threshold = c.plane_threshold;
  o.features.occlusion_ratio = c.occlusion_ratio;
  o.features.grazing_factor = c.grazing_factor;
  o.features.min_range = c.min_range;
  o.map.keyframe_distance = c.keyframe_distance;
  o.map.keyframe_angle_deg = c.keyframe_angle_deg;
  o.map.max_keyframes = c.max_keyframes;
  o.map.edge_voxel = c.edge_voxel;
  o.map.plane_voxel = c.plane_voxel;
  o.registration.max_iterations = c.max_iterations;
  o.registration.solver_iterations = c.solver_iterations;
  o.registration.knn = c.knn;
  o.registration.knn_edge = c.knn_edge;
  o.registration.initial_correspondence_distance = c.initial_correspondence_distance;
  o.registration.max_correspondence_distance = c.max_correspondence_distance;
  o.registration.initial_point_to_plane = c.initial_point_to_plane;
  o.registration.max_point_to_plane = c.max_point_to_plane;
  o.registration.loss_scale = c.loss_scale;
  o.registration.inlier_distance = c.inlier_distance;
  o.registration.min_correspondences = c.min_correspondences;
  o.registration.use_edges = c.use_edges;
  o.registration.degeneracy.degenerate_ratio = c.degenerate_ratio;
  o.registration.degeneracy.well_ratio = c.well_ratio;
  o.registration.degeneracy.degenerate_variance = c.degenerate_variance;
  o.registration.degeneracy.min_residual_sigma = c.min_residual_sigma;
  o.registration.degeneracy.variance_scale_translation = c.variance_scale_translation;
  o.registration.degeneracy.variance_scale_rotation = c.variance_scale_rotation;
  o.registration.degeneracy.floor_translation_sigma = c.floor_translation_sigma;
  o.registration.degeneracy.floor_rotation_sigma = c.floor_rotation_sigma;
  o.registration.degeneracy.partial_variance_exponent = c.partial_variance_exponent;
  o.deskew_accel_gain = c.deskew_accel_gain;
  o.imu_velocity_guess = c.imu_velocity_guess;
  o.fine_start_with_guess = c.fine_start_with_guess;
  o.fine_start_min_inlier_fraction = c.fine_start_min_inlier_fraction;
  o.max_correction_translation = c.max_correction_translation;
  o.max_correction_rotation_deg = c.max_correction_rotation_deg;
  o.scan_voxel = c.scan_voxel;
}

}  // namespace dynamic_fusion_slam
