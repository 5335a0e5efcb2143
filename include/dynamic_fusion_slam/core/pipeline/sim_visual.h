/**
 * @file sim_visual.h
 * @brief The visual front-end's camera model for the simulator's camera: the same calibration
 * `simulate` writes into camera_info (rectified pinhole, right P[3] = -fx * baseline) and the
 * extrinsic T_base_camera it writes into /tf_static, so that the offline pipeline, the tests
 * and the nodelet on a simulated bag all configure the front-end identically.
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/sim_types.h"
#include "dynamic_fusion_slam/core/visual/camera_model.h"
#include "dynamic_fusion_slam/core/visual/visual_odometry.h"

#include <memory>
#include <string>

namespace dynamic_fusion_slam {
namespace core {

/// CameraInfo-like calibration of the simulated left (right = false) or right camera.
visual::CameraCalibration simCalibration(const sim::CameraIntrinsics& K, bool right);

/**
 * A configured visual front-end for the simulated rig: stereo (rig.camera.baseline > 0) or
 * RGB-D, T_body_camera = rig.T_base_camera, sensor_id "stereo" / "rgbd" unless @p options
 * says otherwise (options.sensor_id is kept when it is not the default "stereo").
 * Returns nullptr with a reason in *why when the options or the camera are unusable.
 * @param min_depth_m, max_depth_m RGB-D valid depth range [m].
 */
std::unique_ptr<visual::VisualOdometry> makeSimVisualOdometry(
    const sim::SensorRig& rig, bool rgbd, visual::VisualOdometryOptions options,
    std::string* why, double min_depth_m = 0.3, double max_depth_m = 10.0);

}  // namespace core
}  // namespace dynamic_fusion_slam
