/**
 * @file visual_conversions.h
 * @brief sensor_msgs/CameraInfo and sensor_msgs/Image into the visual core's types, shared by
 * the visual front-end nodelet and the offline bag input (the same checks in both).
 */
#pragma once

#include "dynamic_fusion_slam/core/visual/camera_model.h"
#include "dynamic_fusion_slam/core/visual/visual_odometry.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <memory>
#include <string>

namespace dynamic_fusion_slam {
namespace conversions {

/// CameraInfo -> calibration (fields copied one to one). Returns the calibration's own
/// validate() text, plus "missing camera_info fields" when K is all zero (empty: usable).
std::string calibrationFromMsg(const sensor_msgs::CameraInfo& msg,
                               core::visual::CameraCalibration* out);

/**
 * Intensity image as 8-bit mono: mono8 is shared without a copy (cv_bridge::toCvShare),
 * bgr8/rgb8/bgra8/rgba8 are converted. Any other encoding, an empty image or a step/size
 * mismatch: nullptr and the reason in *why (key "encoding" or "size").
 */
cv_bridge::CvImageConstPtr monoImage(const sensor_msgs::Image::ConstPtr& msg, std::string* why);
/// Depth image shared without a copy: 32FC1 [m] or 16UC1 / mono16 [mm]; nullptr otherwise.
cv_bridge::CvImageConstPtr depthImage(const sensor_msgs::Image::ConstPtr& msg, std::string* why);

}  // namespace conversions

/// A camera as camera_info and TF describe it (the nodelet and the bag input build one).
struct VisualCameraSetup {
  bool rgbd = false;
  core::visual::CameraCalibration left;   ///< left (or RGB-D) camera
  core::visual::CameraCalibration right;  ///< stereo only
  core::Pose3 T_base_camera = core::Pose3::Identity();  ///< left camera -> base
  bool have_T_right_left = false;         ///< both camera frames found on /tf_static
  core::Pose3 T_right_left = core::Pose3::Identity();
};

/**
 * The front-end for a camera setup, the same way the nodelet builds it: a right P with a
 * baseline gives a rectified rig from camera_info, otherwise the rig comes from the raw
 * calibrations and T_right_left. nullptr with the reason in *why when unusable.
 */
std::unique_ptr<core::visual::VisualOdometry> makeVisualOdometry(
    const VisualCameraSetup& setup, core::visual::VisualOdometryOptions options, std::string* why,
    double min_depth_m = 0.3, double max_depth_m = 10.0);

}  // namespace dynamic_fusion_slam
