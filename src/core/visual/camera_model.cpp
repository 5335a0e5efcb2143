#include "dynamic_fusion_slam/core/visual/camera_model.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

namespace {

bool allFinite(const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

bool pUnset(const std::array<double, 12>& P) {
  for (double v : P)
    if (v != 0.0) return false;
  return true;
}

cv::Mat toCvK(const std::array<double, 9>& K) {
  return (cv::Mat_<double>(3, 3) << K[0], K[1], K[2], K[3], K[4], K[5], K[6], K[7], K[8]);
}

}  // namespace

std::string CameraCalibration::validate() const {
  std::ostringstream os;
  if (width <= 0 || height <= 0) os << "image size " << width << "x" << height << " not positive; ";
  if (!allFinite(K.data(), K.size()) || !allFinite(R.data(), R.size()) ||
      !allFinite(P.data(), P.size()) || !allFinite(D.data(), D.size()))
    os << "non-finite calibration values; ";
  if (!(K[0] > 0.0) || !(K[4] > 0.0)) os << "zero or missing intrinsics K (fx, fy must be > 0); ";
  if (K[8] != 1.0) os << "K[8] must be 1; ";
  if (!pUnset(P) && (!(P[0] > 0.0) || !(P[5] > 0.0)))
    os << "projection P set but fx'/fy' not positive; ";
  if (distortion_model == "plumb_bob" || distortion_model == "rational_polynomial") {
    const std::size_t n = D.size();
    if (!(n == 0 || n == 4 || n == 5 || n == 8))
      os << "distortion D has " << n << " coefficients (want 0, 4, 5 or 8); ";
  } else if (distortion_model == "none" || distortion_model.empty()) {
    for (double d : D)
      if (d != 0.0) {
        os << "distortion model 'none' with non-zero D; ";
        break;
      }
  } else {
    os << "unsupported distortion model '" << distortion_model << "'; ";
  }
  // R must be a rotation.
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rm(R.data());
  if ((Rm * Rm.transpose() - Mat3::Identity()).norm() > 1e-4 || Rm.determinant() < 0.0)
    os << "R is not a rotation; ";
  return os.str();
}

bool CameraCalibration::isRectified() const {
  for (double d : D)
    if (d != 0.0) return false;
  const std::array<double, 9> I{{1, 0, 0, 0, 1, 0, 0, 0, 1}};
  for (int i = 0; i < 9; ++i)
    if (std::abs(R[i] - I[i]) > 1e-12) return false;
  if (pUnset(P)) return true;
  return std::abs(P[0] - K[0]) < 1e-9 && std::abs(P[2] - K[2]) < 1e-9 &&
         std::abs(P[5] - K[4]) < 1e-9 && std::abs(P[6] - K[5]) < 1e-9 && std::abs(P[1] - K[1]) < 1e-9;
}

CameraCalibration makeCalibration(int width, int height, double fx, double fy, double cx,
                                  double cy, const std::vector<double>& D) {
  CameraCalibration c;
  c.width = width;
  c.height = height;
  c.D = D;
  c.K = {{fx, 0, cx, 0, fy, cy, 0, 0, 1}};
  return c;
}

std::string PinholeIntrinsics::validate() const {
  std::ostringstream os;
  if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy))
    os << "focal lengths must be positive; ";
  if (!std::isfinite(cx) || !std::isfinite(cy)) os << "principal point not finite; ";
  if (width <= 0 || height <= 0) os << "image size not positive; ";
  return os.str();
}

bool RectifyingCamera::configure(const CameraCalibration& calib, std::string* why) {
  configured_ = false;
  const std::string err = calib.validate();
  if (!err.empty()) {
    if (why) *why = err;
    return false;
  }
  calib_ = calib;
  rectified_.width = calib.width;
  rectified_.height = calib.height;
  if (pUnset(calib.P)) {
    rectified_.fx = calib.K[0];
    rectified_.fy = calib.K[4];
    rectified_.cx = calib.K[2];
    rectified_.cy = calib.K[5];
  } else {
    rectified_.fx = calib.P[0];
    rectified_.fy = calib.P[5];
    rectified_.cx = calib.P[2];
    rectified_.cy = calib.P[6];
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R_rect_raw_(r, c) = calib.R[3 * r + c];
  needs_remap_ = !calib.isRectified();
  if (needs_remap_) {
    const cv::Mat K = toCvK(calib.K);
    const cv::Mat D = cv::Mat(calib.D, true).reshape(1, 1);
    const cv::Mat R = toCvK(calib.R);
    const cv::Mat Pn = (cv::Mat_<double>(3, 3) << rectified_.fx, 0, rectified_.cx, 0,
                        rectified_.fy, rectified_.cy, 0, 0, 1);
    cv::initUndistortRectifyMap(K, D.empty() ? cv::Mat() : D, R, Pn,
                                cv::Size(calib.width, calib.height), CV_16SC2, map1_, map2_);
  } else {
    map1_.release();
    map2_.release();
  }
  configured_ = true;
  return true;
}

cv::Mat RectifyingCamera::rectify(const cv::Mat& raw, int interpolation) const {
  if (!needs_remap_) return raw;
  cv::Mat out;
  cv::remap(raw, out, map1_, map2_, interpolation, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

bool StereoRig::configure(const CameraCalibration& left, const CameraCalibration& right,
                          std::string* why) {
  configured_ = false;
  std::string err;
  if (!left_.configure(left, &err)) {
    if (why) *why = "left camera: " + err;
    return false;
  }
  if (!right_.configure(right, &err)) {
    if (why) *why = "right camera: " + err;
    return false;
  }
  if (left.width != right.width || left.height != right.height) {
    if (why) *why = "left and right image sizes differ";
    return false;
  }
  if (pUnset(right.P)) {
    if (why) *why = "right camera has no projection P (baseline unknown)";
    return false;
  }
  const PinholeIntrinsics& a = left_.intrinsics();
  const PinholeIntrinsics& b = right_.intrinsics();
  if (std::abs(a.fx - b.fx) > 1e-6 * a.fx || std::abs(a.fy - b.fy) > 1e-6 * a.fy ||
      std::abs(a.cy - b.cy) > 1e-3 || std::abs(a.cx - b.cx) > 1e-3) {
    if (why) *why = "left and right rectified projections differ (not a rectified pair)";
    return false;
  }
  baseline_ = -right.P[3] / right.P[0] + left.P[3] / left.P[0];
  if (!(baseline_ > 0.0) || !std::isfinite(baseline_)) {
    if (why) *why = "baseline from right P(0,3) must be positive";
    return false;
  }
  configured_ = true;
  return true;
}

bool StereoRig::configureFromRaw(const CameraCalibration& left, const CameraCalibration& right,
                                 const Pose3& T_right_left, std::string* why) {
  configured_ = false;
  CameraCalibration l = left, r = right;
  l.R = r.R = {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
  l.P.fill(0.0);
  r.P.fill(0.0);
  std::string err = l.validate();
  if (!err.empty()) {
    if (why) *why = "left camera: " + err;
    return false;
  }
  err = r.validate();
  if (!err.empty()) {
    if (why) *why = "right camera: " + err;
    return false;
  }
  if (l.width != r.width || l.height != r.height) {
    if (why) *why = "left and right image sizes differ";
    return false;
  }
  if (!T_right_left.matrix().allFinite() || T_right_left.translation().norm() < 1e-6) {
    if (why) *why = "stereo extrinsic not finite or zero baseline";
    return false;
  }
  cv::Mat R(3, 3, CV_64F), T(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R.at<double>(i, j) = T_right_left.linear()(i, j);
    T.at<double>(i) = T_right_left.translation()(i);
  }
  cv::Mat R1, R2, P1, P2, Q;
  const cv::Size size(l.width, l.height);
  cv::stereoRectify(toCvK(l.K), cv::Mat(l.D, true).reshape(1, 1), toCvK(r.K),
                    cv::Mat(r.D, true).reshape(1, 1), size, R, T, R1, R2, P1, P2, Q,
                    cv::CALIB_ZERO_DISPARITY, 0.0, size);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      l.R[3 * i + j] = R1.at<double>(i, j);
      r.R[3 * i + j] = R2.at<double>(i, j);
    }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) {
      l.P[4 * i + j] = P1.at<double>(i, j);
      r.P[4 * i + j] = P2.at<double>(i, j);
    }
  return configure(l, r, why);
}

Pose3 StereoRig::rawFromRectified() const {
  Pose3 T = Pose3::Identity();
  T.linear() = left_.rectRotation().transpose();
  return T;
}

bool RgbdCamera::configure(const CameraCalibration& calib, double min_depth_m, double max_depth_m,
                           std::string* why) {
  if (!(min_depth_m > 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m)) {
    if (why) *why = "depth range must satisfy 0 < min < max < inf";
    return false;
  }
  min_depth_m_ = min_depth_m;
  max_depth_m_ = max_depth_m;
  return camera_.configure(calib, why);
}

Pose3 RgbdCamera::rawFromRectified() const {
  Pose3 T = Pose3::Identity();
  T.linear() = camera_.rectRotation().transpose();
  return T;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
