/**
 * @file visual_odometry.h
 * @brief The ROS-free visual front-end: stereo or RGB-D frames in, relative body motion with
 * covariance and image-quality figures out (core::SensorMeasurement).
 *
 * Pipeline per frame: input checks -> rectification -> image quality -> KLT tracking ->
 * PnP RANSAC + Ceres refinement against the keyframe's triangulated features (with the
 * per-feature reprojection test and the well-conditioning check) -> keyframe selection
 * (stereo matching / depth lookup of all features when a new keyframe is taken).
 *
 * Frames: the camera frame is the rectified left (or RGB-D) optical frame; T_body_camera in the
 * options is the extrinsic of the *raw* left camera (as in EuRoC's T_BS or a URDF), the
 * rectification rotation is composed internally. The measurement is relative:
 * pose = T_body(t_start)_body(t_end), covariance 6x6 (x y z rx ry rz) right perturbation in the
 * body frame at t_end; it accounts for the pixel noise (residual sigma) and for the
 * triangulation error of the keyframe's landmarks (disparity / depth sigma in the options).
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"
#include "dynamic_fusion_slam/core/visual/camera_model.h"
#include "dynamic_fusion_slam/core/visual/feature_tracker.h"
#include "dynamic_fusion_slam/core/visual/image_quality.h"
#include "dynamic_fusion_slam/core/visual/keyframe_selector.h"
#include "dynamic_fusion_slam/core/visual/motion_estimator.h"
#include "dynamic_fusion_slam/core/visual/stereo_matcher.h"
#include "dynamic_fusion_slam/core/visual/straight_edge.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

/// All tunables of the visual front-end.
struct VisualOdometryOptions {
  std::string sensor_id = "stereo";        ///< copied into every measurement
  Pose3 T_body_camera = Pose3::Identity(); ///< raw left camera -> body
  FeatureTrackerOptions tracker;
  StereoMatcherOptions stereo;
  MotionEstimatorOptions motion;
  KeyframeSelectorOptions keyframe;
  ImageQualityOptions quality;
  /// Landmarks on a long straight edge along their epipolar line (tested at the keyframe, the
  /// epipolar line from the last motion) have their pixel down-weighted along the edge.
  StraightEdgeOptions straight_edge;
  bool convert_color = true;   ///< 8-bit BGR/BGRA converted to mono; false: rejected
  bool reject_frozen = true;   ///< a frame identical to the previous one is dropped
  bool frame_to_frame = false; ///< every frame is a keyframe (re-triangulates each frame)
  int min_keyframe_landmarks = 20;  ///< a keyframe with fewer triangulated features is unusable
  double max_speed_mps = 10.0;      ///< faster relative motion is rejected as implausible [m/s]
  double max_rotation_rate = 6.0;   ///< [rad/s], likewise
  /// A degraded frame (dark/glare/blur/low texture per image_quality.h) on which the motion
  /// fails is dropped, keeping tracks and keyframe, up to this many in a row; then the
  /// front-end re-initialises on the current frame.
  int max_dropped_frames = 10;
  double max_stereo_offset_s = 0.003;  ///< max |t_left - t_right| of a stereo pair [s]
  /// Calibration of the measurement covariance: C = D C_motion D with
  /// D = diag(sqrt(k_t) I3, sqrt(k_r) I3), C_motion the motion estimate's covariance mapped into
  /// the body frame (the Hessian with the residual variance factor and the landmarks'
  /// triangulation covariance). Measured on the simulator (test_visual_sim_consistency.cpp,
  /// 10 s stereo, 640x480): C_motion alone gives NEES/dof 2.4 on indoor_hall and corridor,
  /// the translation axes 2.1-7.1 (worst: lateral), the rotation axes 0.4-2.3; with
  /// k_t = 4, k_r = 1.5 the stated NEES/dof is near 1 on both.
  double covariance_scale_translation = 4.0;
  double covariance_scale_rotation = 1.5;
  /// Empty when usable, else every problem found (also those of the nested options).
  std::string validate() const;
};

/// Wall-clock breakdown of one frame [ms].
struct VisualTiming {
  double rectify_ms = 0.0;
  double quality_ms = 0.0;
  double tracking_ms = 0.0;   ///< pyramids + KLT + detection
  double stereo_ms = 0.0;     ///< stereo matching / depth lookup (keyframes only)
  double motion_ms = 0.0;     ///< PnP RANSAC + refinement + covariance
  double total_ms = 0.0;
};

/// The outcome of one frame.
struct VisualOdometryResult {
  SensorMeasurement measurement;  ///< valid=false when no trustworthy motion (see reason)
  std::string reason;             ///< why invalid; empty when valid
  bool accepted = false;          ///< the frame passed the input checks and updated the state
  bool keyframe = false;          ///< this frame became the keyframe
  std::string keyframe_reason;    ///< why a keyframe was taken (selector criteria, or the motion failed)
  ImageQuality image_quality;     ///< figures of the (left) image
  MotionEstimate motion;          ///< the raw estimate against the keyframe (camera frame)
  int landmark_count = 0;         ///< triangulated features of the current keyframe
  double median_depth_m = 0.0;    ///< median depth of the keyframe's landmarks [m]
  VisualTiming timing;
};

/**
 * Visual odometry against keyframes. Not thread-safe; one instance per camera. Never throws
 * on bad input: it returns valid=false with a reason and keeps its state.
 */
class VisualOdometry {
 public:
  explicit VisualOdometry(const VisualOdometryOptions& options = VisualOdometryOptions());

  /// Options as given; check optionsError() before use.
  const VisualOdometryOptions& options() const { return options_; }
  /// Empty when the options are valid (otherwise every frame is rejected with this).
  const std::string& optionsError() const { return options_error_; }

  /// Sets a configured stereo rig (resets the state). False if the rig is not configured.
  bool setStereoRig(const StereoRig& rig, std::string* why = nullptr);
  /// Sets a configured RGB-D camera (resets the state).
  bool setRgbdCamera(const RgbdCamera& camera, std::string* why = nullptr);

  /**
   * One stereo pair (raw or rectified as the rig says), 8-bit mono (colour converted if
   * allowed), same size as the calibration. @param t stamp [s], strictly increasing.
   */
  VisualOdometryResult processStereo(double t, const cv::Mat& left, const cv::Mat& right);
  /// As above with both stamps [s]: a pair further apart than max_stereo_offset_s is rejected
  /// as unsynchronised; the left stamp is the frame's time.
  VisualOdometryResult processStereo(double t_left, double t_right, const cv::Mat& left,
                                     const cv::Mat& right);
  /**
   * One RGB-D frame: intensity (8-bit mono or colour) and a registered depth image,
   * CV_32FC1 in metres or CV_16UC1 in millimetres (0 / NaN = no depth).
   */
  VisualOdometryResult processRgbd(double t, const cv::Mat& image, const cv::Mat& depth);

  /// The last accepted (rectified) image with the tracks drawn: green = landmark inlier with
  /// its flow line, blue = feature without depth yet, red = rejected by the reprojection test.
  cv::Mat drawTracks() const;
  /// Forget tracks, keyframe and stamps (the camera model and options stay).
  void reset();

  const FeatureTracker& tracker() const { return tracker_; }
  /// Extrinsic of the rectified camera frame in the body frame.
  const Pose3& bodyFromCamera() const { return T_body_rect_; }

 private:
  struct Landmark {
    Vec3 p_kf;             ///< in the keyframe's camera frame [m]
    cv::Point2f px_kf;     ///< pixel in the keyframe
    float disparity = 0.f;
    Mat3 cov_kf = Mat3::Zero();  ///< triangulation covariance in the keyframe frame [m^2]
    Eigen::Vector2d weak_dir = Eigen::Vector2d::Zero();  ///< along a straight edge (or zero)
  };
  enum class Mode { None, Stereo, Rgbd };

  VisualOdometryResult reject(VisualOdometryResult r, const std::string& why);
  /// An empty (not yet valid) result for a frame at @p t.
  VisualOdometryResult startResult(double t, SensorKind kind) const;
  /// The checks both input paths share (options, camera model, stamp, sizes against each other
  /// and the calibration): empty when the frame may be processed, else why it is refused.
  std::string admissionError(double t, Mode mode, const cv::Mat& image, const cv::Mat& second,
                             const char* size_mismatch) const;
  bool toMono(const cv::Mat& in, cv::Mat* out, std::string* why) const;
  VisualOdometryResult processFrame(double t, const cv::Mat& mono, const cv::Mat& second,
                                    VisualOdometryResult res);
  void makeKeyframe(double t, const cv::Mat& rect, const cv::Mat& second,
                    VisualOdometryResult* res);
  void fillQuality(VisualOdometryResult* res) const;

  VisualOdometryOptions options_;
  std::string options_error_;
  Mode mode_ = Mode::None;
  StereoRig rig_;
  RgbdCamera rgbd_;
  PinholeIntrinsics K_;
  Pose3 T_body_rect_ = Pose3::Identity();

  ImageQualityAnalyzer quality_;
  FeatureTracker tracker_;
  StereoMatcher matcher_;
  MotionEstimator estimator_;
  KeyframeSelector selector_;

  bool has_frame_ = false;        ///< an accepted frame exists
  bool has_keyframe_ = false;
  double last_t_ = 0.0;           ///< stamp of the last accepted frame [s]
  double keyframe_t_ = 0.0;
  Pose3 T_kf_prev_ = Pose3::Identity();  ///< camera: keyframe <- last accepted frame
  std::unordered_map<std::int64_t, Landmark> landmarks_;
  int keyframe_landmarks_ = 0;
  double median_depth_ = 0.0;
  int dropout_count_ = 0;
  int consecutive_drops_ = 0;

  cv::Mat last_image_;
  std::vector<cv::Point2f> last_outliers_;
};

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
