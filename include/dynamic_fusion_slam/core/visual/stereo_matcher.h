/**
 * @file stereo_matcher.h
 * @brief Depth for features: left-to-right KLT along the epipolar line of a rectified pair
 * (same row within a tolerance, right-to-left check), triangulation with parallax and depth
 * range checks; or the depth image of an RGB-D camera.
 *
 * 3D points are in the rectified left (or RGB-D) camera frame, metres.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"
#include "dynamic_fusion_slam/core/visual/camera_model.h"
#include "dynamic_fusion_slam/core/visual/feature_tracker.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

/// Tunables of the stereo / depth lookup.
struct StereoMatcherOptions {
  int klt_window = 21;            ///< [px], odd
  int klt_levels = 3;
  double max_row_error_px = 1.5;  ///< |v_right - v_left| allowed on the rectified pair [px]
  double lr_check_px = 1.0;       ///< right-to-left KLT must come back within this [px]
  double min_disparity_px = 1.0;  ///< below this, depth is too uncertain [px]
  double min_parallax_deg = 0.3;  ///< baseline angle seen from the point [deg]
  double min_depth_m = 0.3;       ///< depth range kept [m]
  double max_depth_m = 30.0;
  /// RGB-D: max relative depth spread in the 3x3 neighbourhood (depth edge rejection).
  double max_depth_spread = 0.05;
  std::string validate() const;
};

/// Depth of one feature.
struct DepthResult {
  bool ok = false;
  Vec3 point = Vec3::Zero();   ///< in the left/RGB-D camera frame [m]
  float disparity = 0.f;       ///< [px] (stereo only)
};

/// Stereo matcher on rectified pyramids (built with the same window and levels).
class StereoMatcher {
 public:
  explicit StereoMatcher(const StereoMatcherOptions& options = StereoMatcherOptions())
      : options_(options) {}
  /**
   * Matches `left_pts` into the right image. `disparity_guess` (one per point, or empty) seeds
   * KLT with u_right = u_left - guess; unknown guesses should be 0 or negative (then 0 is used).
   */
  std::vector<DepthResult> match(const Pyramid& left, const Pyramid& right,
                                 const std::vector<cv::Point2f>& left_pts,
                                 const PinholeIntrinsics& K, double baseline_m,
                                 const std::vector<float>& disparity_guess = {}) const;
  /// Depth from a CV_32FC1 depth image [m] registered to the intensity image.
  std::vector<DepthResult> lookupDepth(const cv::Mat& depth_m, const std::vector<cv::Point2f>& pts,
                                       const PinholeIntrinsics& K) const;
  const StereoMatcherOptions& options() const { return options_; }

 private:
  StereoMatcherOptions options_;
};

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
