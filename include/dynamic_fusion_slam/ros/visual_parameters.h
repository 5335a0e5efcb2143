/**
 * @file visual_parameters.h
 * @brief The visual front-end nodelet's parameters, loaded and validated in one place: static
 * rosparams (mode, synchronisation, queue, frames, sensor id, diagnostics) and the
 * dynamic_reconfigure tunables (cfg/Visual.cfg) cleaned and copied into the core options.
 */
#pragma once

#include "dynamic_fusion_slam/core/visual/visual_odometry.h"

#include <dynamic_fusion_slam/VisualConfig.h>
#include <ros/node_handle.h>

#include <string>

namespace dynamic_fusion_slam {

/// Static parameters of VisualFrontendNodelet (all in the private namespace).
struct VisualNodeletOptions {
  enum class Mode { Stereo, Rgbd };
  enum class Sync { Exact, Approximate };
  Mode mode = Mode::Stereo;          ///< "stereo" | "rgbd"
  Sync sync = Sync::Exact;           ///< "exact" | "approximate" (message_filters policy)
  int queue_size = 10;               ///< synchroniser / subscriber queue [messages]
  std::string base_frame = "base_link";  ///< body frame of the measurements (REP-105)
  /// Camera frame override; empty: the image header's frame_id (the TF lookup target).
  std::string camera_frame;
  std::string sensor_id;             ///< default "stereo" / "rgbd" per mode
  double tf_timeout = 0.5;           ///< wait for base <- camera on /tf_static per frame [s]
  double min_depth = 0.3;            ///< RGB-D valid depth [m]
  double max_depth = 10.0;
  bool publish_invalid = true;       ///< also publish valid=false measurements (quality only)
  double expected_rate = 20.0;       ///< camera rate for the frequency diagnostics [Hz]
  double rate_tolerance = 0.5;       ///< accepted relative deviation from expected_rate
  double warn_throttle = 5.0;        ///< [s] between repeated warnings

  /// Empty when valid, else every problem found.
  std::string validate() const;
};

/// Reads every static parameter from @p pnh; empty string when valid, else what is wrong.
std::string loadVisualOptions(const ros::NodeHandle& pnh, VisualNodeletOptions& out);

/// Cleans a reconfigure request in place: odd window/block sizes, min <= max pairs.
void cleanVisualConfig(dynamic_fusion_slam::VisualConfig& config);
/// Copies the (cleaned) tunables into the core options (the rest of @p out is kept).
void applyVisualConfig(const dynamic_fusion_slam::VisualConfig& config,
                       core::visual::VisualOdometryOptions& out);

}  // namespace dynamic_fusion_slam
