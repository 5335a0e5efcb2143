/**
 * @file map_parameters.h
 * @brief The map nodelet's parameters, loaded and validated in one place: frames, input
 * queue, TF wait, deskew, publishing period and colouring, the save prefix, and the core
 * mapping options (octomap/..., points/..., grid/..., insert_every_n) in the private namespace.
 */
#pragma once

#include "dynamic_fusion_slam/core/mapping/mapper.h"

#include <ros/node_handle.h>

#include <string>

namespace dynamic_fusion_slam {

/// Parameters of MapNodelet (all in the private namespace).
struct MapNodeletOptions {
  std::string map_frame = "map";   ///< frame of the maps (REP-105; the fused poses)
  /// Sensor frame override; empty: the cloud header's frame_id (the TF lookup source).
  std::string sensor_frame;
  int queue_size = 3;              ///< clouds waiting for TF / insertion; beyond: oldest dropped
  /// [s] how long a cloud waits for map <- sensor at its stamps (sweep start and end) before
  /// it is dropped (drop_no_transform)
  double tf_wait = 1.0;
  bool deskew = true;              ///< per-point times + poses at sweep start and end
  double publish_period = 2.0;     ///< [s] wall clock between map publications (only when changed) and diagnostics
  /// Marker colours by height: z mapped over [color_z_min, color_z_max] (map frame);
  /// equal values: the occupied bounding box is used.
  double color_z_min = 0.0;
  double color_z_max = 0.0;
  std::string save_prefix = "/tmp/dfs_map";  ///< default of ~save_map's path_prefix
  double warn_throttle = 5.0;      ///< [s] between repeated warnings
  /// Nice value of the insertion thread (0..19): mapping is background work, the front-ends
  /// and the fusion in the same manager come first on a busy CPU.
  int worker_nice = 10;
  core::mapping::MapperOptions mapper;  ///< octomap/..., points/..., grid/..., insert_every_n

  /// Empty when valid, else every problem found.
  std::string validate() const;
};

/// Reads every parameter from @p pnh; empty string when valid, else what is wrong.
std::string loadMapOptions(const ros::NodeHandle& pnh, MapNodeletOptions& out);

}  // namespace dynamic_fusion_slam
