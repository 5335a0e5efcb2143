#include "dynamic_fusion_slam/core/pipeline/sim_visual.h"

namespace dynamic_fusion_slam {
namespace core {

visual::CameraCalibration simCalibration(const sim::CameraIntrinsics& K, bool right) {
  visual::CameraCalibration c;
  c.width = K.width;
  c.height = K.height;
  c.distortion_model = "plumb_bob";
  c.D.assign(5, 0.0);
  c.K = {{K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0}};
  c.R = {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
  c.P = {{K.fx, 0.0, K.cx, right ? -K.fx * K.baseline : 0.0, 0.0, K.fy, K.cy, 0.0, 0.0, 0.0, 1.0,
          0.0}};
  return c;
}

std::unique_ptr<visual::VisualOdometry> makeSimVisualOdometry(
    const sim::SensorRig& rig, bool rgbd, visual::VisualOdometryOptions options,
    std::string* why, double min_depth_m, double max_depth_m) {
  options.T_body_camera = rig.T_base_camera;
  if (rgbd && options.sensor_id == "stereo") options.sensor_id = "rgbd";
  auto vo = std::make_unique<visual::VisualOdometry>(options);
  if (!vo->optionsError().empty()) {
    if (why) *why = "visual options: " + vo->optionsError();
    return nullptr;
  }
  std::string err;
  bool ok = false;
  if (rgbd) {
    visual::RgbdCamera cam;
    ok = cam.configure(simCalibration(rig.camera, false), min_depth_m, max_depth_m, &err) &&
         vo->setRgbdCamera(cam, &err);
  } else {
    visual::StereoRig stereo;
    ok = stereo.configure(simCalibration(rig.camera, false), simCalibration(rig.camera, true),
                          &err) &&
         vo->setStereoRig(stereo, &err);
  }
  if (!ok) {
    if (why) *why = "visual camera: " + err;
    return nullptr;
  }
  return vo;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
