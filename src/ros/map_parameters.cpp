#include "dynamic_fusion_slam/ros/map_parameters.h"

#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {

namespace {
bool badFrame(const std::string& f) {
  return f.empty() || f[0] == '/' || f.find(' ') != std::string::npos;
}

/// pnh.param for a std::size_t (rosparam has no unsigned type): negative values fail.
bool paramSize(const ros::NodeHandle& pnh, const std::string& name, std::size_t& v) {
  int i = static_cast<int>(v);
  pnh.param(name, i, i);
  if (i < 0) return false;
  v = static_cast<std::size_t>(i);
  return true;
}
}  // namespace

std::string MapNodeletOptions::validate() const {
  std::ostringstream err;
  if (badFrame(map_frame)) err << "map_frame '" << map_frame << "' must be non-empty without '/'; ";
  if (!sensor_frame.empty() && badFrame(sensor_frame)) err << "sensor_frame '" << sensor_frame << "' invalid; ";
  if (!sensor_frame.empty() && sensor_frame == map_frame) err << "sensor_frame equals map_frame; ";
  if (queue_size < 1 || queue_size > 100) err << "queue_size must be in [1, 100]; ";
  if (!(tf_wait >= 0.0 && tf_wait <= 30.0)) err << "tf_wait must be in [0, 30] s; ";
  if (!(publish_period >= 0.05 && publish_period <= 3600.0)) err << "publish_period must be in [0.05, 3600] s; ";
  if (!(std::isfinite(color_z_min) && std::isfinite(color_z_max) && color_z_min <= color_z_max))
    err << "need finite color_z_min <= color_z_max; ";
  if (save_prefix.empty()) err << "save_prefix must not be empty; ";
  if (!(warn_throttle >= 0.0)) err << "warn_throttle must be >= 0; ";
  if (worker_nice < 0 || worker_nice > 19) err << "worker_nice must be in [0, 19]; ";
  err << mapper.validate();
  return err.str();
}

std::string loadMapOptions(const ros::NodeHandle& pnh, MapNodeletOptions& o) {
  std::string err;
  pnh.param("map_frame", o.map_frame, o.map_frame);
  pnh.param("sensor_frame", o.sensor_frame, o.sensor_frame);
  pnh.param("queue_size", o.queue_size, o.queue_size);
  pnh.param("tf_wait", o.tf_wait, o.tf_wait);
  pnh.param("deskew", o.deskew, o.deskew);
  pnh.param("publish_period", o.publish_period, o.publish_period);
  pnh.param("color_z_min", o.color_z_min, o.color_z_min);
  pnh.param("color_z_max", o.color_z_max, o.color_z_max);
  pnh.param("save_prefix", o.save_prefix, o.save_prefix);
  pnh.param("warn_throttle", o.warn_throttle, o.warn_throttle);
  pnh.param("worker_nice", o.worker_nice, o.worker_nice);

  core::mapping::MapperOptions& m = o.mapper;
  pnh.param("insert_every_n", m.insert_every_n, m.insert_every_n);
  core::mapping::OctomapOptions& oc = m.octomap;
  pnh.param("octomap/resolution", oc.resolution, oc.resolution);
  pnh.param("octomap/min_range", oc.min_range, oc.min_range);
  pnh.param("octomap/max_range", oc.max_range, oc.max_range);
  pnh.param("octomap/prob_hit", oc.prob_hit, oc.prob_hit);
  pnh.param("octomap/prob_miss", oc.prob_miss, oc.prob_miss);
  pnh.param("octomap/clamping_min", oc.clamping_min, oc.clamping_min);
  pnh.param("octomap/clamping_max", oc.clamping_max, oc.clamping_max);
  pnh.param("octomap/occupancy_threshold", oc.occupancy_threshold, oc.occupancy_threshold);
  pnh.param("octomap/discretize", oc.discretize, oc.discretize);
  pnh.param("octomap/batch_insertion", oc.batch_insertion, oc.batch_insertion);
  pnh.param("octomap/lazy_eval", oc.lazy_eval, oc.lazy_eval);
  pnh.param("octomap/height_filter", oc.height_filter, oc.height_filter);
  pnh.param("octomap/min_z", oc.min_z, oc.min_z);
  pnh.param("octomap/max_z", oc.max_z, oc.max_z);
  core::mapping::PointMapOptions& pm = m.points;
  pnh.param("points/min_distance", pm.min_distance, pm.min_distance);
  if (!paramSize(pnh, "points/max_points", pm.max_points)) err += "points/max_points must be >= 0; ";
  pnh.param("points/min_range", pm.min_range, pm.min_range);
  pnh.param("points/max_range", pm.max_range, pm.max_range);
  core::mapping::OccupancyGrid2DOptions& g = m.grid;
  pnh.param("grid/resolution", g.resolution, g.resolution);
  pnh.param("grid/x_min", g.x_min, g.x_min);
  pnh.param("grid/x_max", g.x_max, g.x_max);
  pnh.param("grid/y_min", g.y_min, g.y_min);
  pnh.param("grid/y_max", g.y_max, g.y_max);
  pnh.param("grid/floor_z", g.floor_z, g.floor_z);
  pnh.param("grid/slice_min", g.slice_min, g.slice_min);
  pnh.param("grid/slice_max", g.slice_max, g.slice_max);
  pnh.param("grid/min_range", g.min_range, g.min_range);
  pnh.param("grid/max_range", g.max_range, g.max_range);
  pnh.param("grid/angular_bins", g.angular_bins, g.angular_bins);
  pnh.param("grid/update_certainty", g.update_certainty, g.update_certainty);
  return err + o.validate();
}

}  // namespace dynamic_fusion_slam
