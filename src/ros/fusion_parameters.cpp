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

}  // namespace dynamic_fusion_slam
