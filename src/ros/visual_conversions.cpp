#include "dynamic_fusion_slam/ros/visual_conversions.h"

#include <sensor_msgs/image_encodings.h>

#include <algorithm>

namespace dynamic_fusion_slam {
namespace conversions {

namespace enc = sensor_msgs::image_encodings;

std::string calibrationFromMsg(const sensor_msgs::CameraInfo& msg,
                               core::visual::CameraCalibration* out) {
  core::visual::CameraCalibration c;
  c.width = static_cast<int>(msg.width);
  c.height = static_cast<int>(msg.height);
  c.distortion_model = msg.distortion_model.empty() ? "plumb_bob" : msg.distortion_model;
  c.D = msg.D;
  std::copy(msg.K.begin(), msg.K.end(), c.K.begin());
  std::copy(msg.R.begin(), msg.R.end(), c.R.begin());
  std::copy(msg.P.begin(), msg.P.end(), c.P.begin());
  // A CameraInfo with an all-zero R (uncalibrated driver default) means "no rectification".
  if (std::all_of(c.R.begin(), c.R.end(), [](double v) { return v == 0.0; }))
    c.R = {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
  if (std::all_of(c.K.begin(), c.K.end(), [](double v) { return v == 0.0; }))
    return "missing camera_info (all-zero K)";
  const std::string err = c.validate();
  if (err.empty() && out) *out = c;
  return err;
}

namespace {
bool checkLayout(const sensor_msgs::Image& m, int bytes_per_pixel, std::string* why) {
  if (m.width == 0 || m.height == 0 || m.data.empty()) {
    if (why) *why = "size: empty image";
    return false;
  }
  if (m.step < m.width * static_cast<unsigned>(bytes_per_pixel) ||
      m.data.size() < static_cast<std::size_t>(m.step) * m.height) {
    if (why) *why = "size: step/data do not match width x height";
    return false;
  }
  return true;
}
}  // namespace

cv_bridge::CvImageConstPtr monoImage(const sensor_msgs::Image::ConstPtr& msg, std::string* why) {
  const std::string& e = msg->encoding;
  int bpp = 0;
  if (e == enc::MONO8) bpp = 1;
  else if (e == enc::BGR8 || e == enc::RGB8) bpp = 3;
  else if (e == enc::BGRA8 || e == enc::RGBA8) bpp = 4;
  if (bpp == 0) {
    if (why) *why = "encoding: '" + e + "' is not mono8, bgr8, rgb8, bgra8 or rgba8";
    return nullptr;
  }
  if (!checkLayout(*msg, bpp, why)) return nullptr;
  try {
    return cv_bridge::toCvShare(msg, enc::MONO8);  // no copy for mono8
  } catch (const cv_bridge::Exception& ex) {
    if (why) *why = std::string("encoding: ") + ex.what();
    return nullptr;
  }
}

cv_bridge::CvImageConstPtr depthImage(const sensor_msgs::Image::ConstPtr& msg, std::string* why) {
  const std::string& e = msg->encoding;
  int bpp = 0;
  if (e == enc::TYPE_32FC1) bpp = 4;
  else if (e == enc::TYPE_16UC1 || e == enc::MONO16) bpp = 2;
  if (bpp == 0) {
    if (why) *why = "encoding: depth '" + e + "' is not 32FC1, 16UC1 or mono16";
    return nullptr;
  }
  if (!checkLayout(*msg, bpp, why)) return nullptr;
  try {
    return cv_bridge::toCvShare(msg);  // as it is, no copy
  } catch (const cv_bridge::Exception& ex) {
    if (why) *why = std::string("encoding: ") + ex.what();
    return nullptr;
  }
}

}  // namespace conversions

std::unique_ptr<core::visual::VisualOdometry> makeVisualOdometry(
    const VisualCameraSetup& setup, core::visual::VisualOdometryOptions options, std::string* why,
    double min_depth_m, double max_depth_m) {
  options.T_body_camera = setup.T_base_camera;
  auto vo = std::make_unique<core::visual::VisualOdometry>(options);
  std::string err = vo->optionsError();
  bool ok = err.empty();
  if (ok && setup.rgbd) {
    core::visual::RgbdCamera cam;
    ok = cam.configure(setup.left, min_depth_m, max_depth_m, &err) && vo->setRgbdCamera(cam, &err);
  } else if (ok) {
    core::visual::StereoRig rig;
    if (setup.right.P[3] != 0.0) {
      ok = rig.configure(setup.left, setup.right, &err);
    } else if (setup.have_T_right_left) {
      ok = rig.configureFromRaw(setup.left, setup.right, setup.T_right_left, &err);
    } else {
      ok = false;
      err = "right camera_info has no baseline and no left->right transform is known";
    }
    ok = ok && vo->setStereoRig(rig, &err);
  }
  if (!ok) {
    if (why) *why = err;
    return nullptr;
  }
  return vo;
}

}  // namespace dynamic_fusion_slam
