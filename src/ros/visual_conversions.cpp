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
}  // namespace dynamic_fusion_slam
