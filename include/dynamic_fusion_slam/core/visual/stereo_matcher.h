/**
 * @file stereo_matcher.h
 * @brief Depth for features: normalised cross-correlation search along the epipolar line (the
 * same row) of a rectified pair with a left-right check, sub-pixel disparity by a Lucas-Kanade
 * on a slanted plane at the feature's own sub-pixel position, triangulation with parallax and
 * depth-range checks; or the depth image of an RGB-D camera.
 *
 * 3D points are in the rectified left (or RGB-D) camera frame, metres.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"
#include "dynamic_fusion_slam/core/visual/camera_model.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

/// Tunables of the stereo / depth lookup.
struct StereoMatcherOptions {
  int block_size = 11;            ///< patch of the row search (normalised cross-correlation), odd
  int search_range_px = 96;       ///< disparities searched along the row: [0, search_range_px]
  int guess_radius_px = 4;        ///< with a disparity guess: [guess - r, guess + r] searched
  double min_block_score = 0.7;   ///< minimum normalised cross-correlation of the row search
  /// Rows searched either side of the feature's row (rectification error) [px]. 0 on a well
  /// rectified pair: with +-1 the matcher took neighbouring rows along oblique edges (the
  /// corridor's wall-floor lines, 45 % of those features) at a disparity off by the edge slope.
  int row_search_px = 0;
  /// Sub-pixel disparity by Lucas-Kanade on a slanted plane at the feature's sub-pixel position
  /// (true), or by a parabola through the ZNCC scores at its rounded pixel (false).
  bool subpixel_lk = true;
  double lr_check_px = 1.0;       ///< the right patch searched back must land within this [px]
  double min_disparity_px = 1.0;  ///< below this, depth is too uncertain [px]
  double min_parallax_deg = 0.3;  ///< baseline angle seen from the point [deg]
  double min_depth_m = 0.3;       ///< depth range kept [m]
  double max_depth_m = 30.0;
  /// RGB-D: max relative depth spread in the 3x3 neighbourhood (depth edge rejection).
  double max_depth_spread = 0.05;
  /// Standard deviation of a stereo disparity [px], for the landmark covariance.
  double disparity_sigma_px = 0.3;
  /// RGB-D depth standard deviation = coefficient * z^2 [1/m] (structured light ~0.0015-0.003).
  double rgbd_depth_sigma_coeff = 0.002;
  std::string validate() const;
};

/// Depth of one feature.
struct DepthResult {
  bool ok = false;
  Vec3 point = Vec3::Zero();   ///< in the left/RGB-D camera frame [m]
  float disparity = 0.f;       ///< [px] (stereo only)
  Mat3 covariance = Mat3::Zero();  ///< of `point` [m^2], along the viewing ray (depth error)
};

/// Stereo matcher on rectified pairs.
class StereoMatcher {
 public:
  explicit StereoMatcher(const StereoMatcherOptions& options = StereoMatcherOptions())
      : options_(options) {}
  /**
   * Matches `left_pts` (pixels of the rectified left image) into the rectified right image
   * (both 8-bit mono, same size). `disparity_guess` (empty, or one per point; <= 0 = none)
   * narrows the row search to +-guess_radius_px around a predicted disparity [px]. Entries
   * that fail a check have ok = false.
   */
  std::vector<DepthResult> match(const cv::Mat& left, const cv::Mat& right,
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
