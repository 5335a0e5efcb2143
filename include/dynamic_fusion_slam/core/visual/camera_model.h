/**
 * @file camera_model.h
 * @brief Pinhole cameras with radial-tangential ("plumb_bob") distortion, the rectified stereo
 * rig and the RGB-D camera used by the visual front-end.
 *
 * The calibration mirrors sensor_msgs/CameraInfo (K, D, R, P, row-major) so that the ROS layer
 * copies fields one to one. Pixels are (u right, v down); camera frames are optical
 * (z forward, x right, y down), in metres.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <opencv2/core.hpp>

#include <array>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

/// The fields of sensor_msgs/CameraInfo the front-end needs (same meaning, row-major).
struct CameraCalibration {
  int width = 0;                          ///< [px]
  int height = 0;                         ///< [px]
  std::string distortion_model = "plumb_bob";  ///< "plumb_bob", "rational_polynomial" or "none"
  std::vector<double> D;                  ///< k1 k2 p1 p2 [k3 [k4 k5 k6]]; empty = no distortion
  std::array<double, 9> K{{0, 0, 0, 0, 0, 0, 0, 0, 0}};  ///< raw intrinsics fx 0 cx; 0 fy cy; 0 0 1
  std::array<double, 9> R{{1, 0, 0, 0, 1, 0, 0, 0, 1}};  ///< rectification rotation (raw -> rectified)
  std::array<double, 12> P{{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}};  ///< rectified projection; all 0: use K

  /// Empty string when usable, otherwise what is wrong (zero intrinsics, bad size, ...).
  std::string validate() const;
  /// True when D is all zero (or empty) and R is identity and P (if set) equals K.
  bool isRectified() const;
};

/// Calibration from fx, fy, cx, cy and plumb_bob coefficients (e.g. EuRoC sensor.yaml).
CameraCalibration makeCalibration(int width, int height, double fx, double fy, double cx,
                                  double cy, const std::vector<double>& D = {});

/// Ideal pinhole intrinsics of a rectified image.
struct PinholeIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  ///< [px]
  int width = 0, height = 0;                        ///< [px]

  /// Pixel of a point in the camera frame (z must be > 0).
  cv::Point2d project(const Vec3& p_cam) const {
    return {fx * p_cam.x() / p_cam.z() + cx, fy * p_cam.y() / p_cam.z() + cy};
  }
  /// Point at depth z [m] along the ray of pixel (u, v).
  Vec3 backProject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  bool contains(const cv::Point2f& p, float border = 0.f) const {
    return p.x >= border && p.y >= border && p.x < width - 1 - border &&
           p.y < height - 1 - border;
  }
  std::string validate() const;
};

/**
 * Undistorts and rectifies one camera's images with cv::initUndistortRectifyMap (the maps are
 * built once). When the calibration is already rectified the image passes through untouched.
 */
class RectifyingCamera {
 public:
  RectifyingCamera() = default;
  /// Builds the maps; returns false and a reason in *why when the calibration is unusable.
  bool configure(const CameraCalibration& calib, std::string* why);
  bool configured() const { return configured_; }
  /// Rectified image (a shallow copy when no remap is needed). Input must be width x height.
  cv::Mat rectify(const cv::Mat& raw, int interpolation = 1 /*cv::INTER_LINEAR*/) const;
  /// Intrinsics of the rectified image (from P, or K when P is unset).
  const PinholeIntrinsics& intrinsics() const { return rectified_; }
  /// Rotation R_rect_raw (points of the raw camera frame into the rectified frame).
  const Mat3& rectRotation() const { return R_rect_raw_; }
  bool needsRemap() const { return needs_remap_; }
  const CameraCalibration& calibration() const { return calib_; }

 private:
  CameraCalibration calib_;
  PinholeIntrinsics rectified_;
  Mat3 R_rect_raw_ = Mat3::Identity();
  cv::Mat map1_, map2_;
  bool needs_remap_ = false;
  bool configured_ = false;
};

/**
 * A rectified stereo pair. Built either from two CameraInfo-like calibrations (R, P set as the
 * ROS stereo pipeline publishes them: right P(0,3) = -fx * baseline), or from two raw
 * calibrations and the extrinsic between the cameras (cv::stereoRectify computes R and P).
 * The odometry frame is the rectified left camera frame.
 */
class StereoRig {
 public:
  StereoRig() = default;
  /// From CameraInfo pairs; false with a reason when unusable (zero baseline, sizes differ...).
  bool configure(const CameraCalibration& left, const CameraCalibration& right, std::string* why);
  /**
   * From raw calibrations (R, P ignored) and T_right_left (points of the left camera frame into
   * the right camera frame). Rectifies with alpha = 0 (no invalid border pixels).
   */
  bool configureFromRaw(const CameraCalibration& left, const CameraCalibration& right,
                        const Pose3& T_right_left, std::string* why);
  bool configured() const { return configured_; }

  const RectifyingCamera& left() const { return left_; }
  const RectifyingCamera& right() const { return right_; }
  /// Rectified intrinsics shared by both images.
  const PinholeIntrinsics& intrinsics() const { return left_.intrinsics(); }
  /// Baseline [m] (> 0, right camera along +x of the rectified left frame).
  double baseline() const { return baseline_; }
  /// T_leftraw_leftrect: rectified left frame into the raw left camera frame.
  Pose3 rawFromRectified() const;

 private:
  RectifyingCamera left_, right_;
  double baseline_ = 0.0;
  bool configured_ = false;
};

/**
 * An RGB-D camera: the intensity image and a depth image registered to it (same size, depth in
 * metres along the optical axis, 0/NaN = no depth).
 */
class RgbdCamera {
 public:
  RgbdCamera() = default;
  bool configure(const CameraCalibration& calib, double min_depth_m, double max_depth_m,
                 std::string* why);
  bool configured() const { return camera_.configured(); }
  const RectifyingCamera& camera() const { return camera_; }
  const PinholeIntrinsics& intrinsics() const { return camera_.intrinsics(); }
  double minDepth() const { return min_depth_m_; }
  double maxDepth() const { return max_depth_m_; }
  /// T_raw_rect of the colour camera (identity unless R is set).
  Pose3 rawFromRectified() const;

 private:
  RectifyingCamera camera_;
  double min_depth_m_ = 0.1;
  double max_depth_m_ = 10.0;
};

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
