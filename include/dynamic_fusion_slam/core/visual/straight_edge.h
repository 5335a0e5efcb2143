/**
 * @file straight_edge.h
 * @brief Test for a long straight intensity edge through a feature along its epipolar line.
 *
 * A KLT window on such an edge (e.g. the wall-floor crease of a corridor seen while driving
 * along it) is constrained across the edge only: along it the track follows the texture of the
 * faces on both sides, which move differently from the edge itself. The tracked pixel is then
 * unreliable along the edge; the motion estimate down-weights that component
 * (MotionEstimator, weak directions). Pixels are (u right, v down) in the rectified image.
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

/// Tunables of the straight-edge test.
struct StraightEdgeOptions {
  bool enabled = true;
  double half_length_px = 30.0;   ///< the edge is sampled this far either side of the feature [px]
  double max_offset_px = 4.5;     ///< the edge may pass this far beside the feature [px]
  double max_angle_deg = 4.0;     ///< and this far off the epipolar direction [deg]
  double min_contrast = 3.0;      ///< mean intensity step across the edge [grey levels]
  double min_t = 4.0;             ///< mean step over its standard error along the edge
  /// The step less the intensity slope 3 px beside the edge, on the flatter side, over its
  /// standard error (0: off): a smooth ramp (low-frequency texture, shading) has the same slope
  /// beside the line and is no edge.
  double min_side_t = 4.0;
  double min_motion_m = 0.005;    ///< below this camera translation there is no epipolar direction [m]
  std::string validate() const;
};

/// Unit image direction of the epipolar line through @p px for the camera translation
/// @p v_cur (the current camera's motion expressed in its own frame [m]); zero when the
/// translation is below @p min_motion_m or @p px is at the epipole.
Eigen::Vector2d epipolarDirection(const cv::Point2f& px, const Vec3& v_cur, const PinholeIntrinsics& K,
                                  double min_motion_m);

/**
 * The direction of a long straight edge through (or beside) @p px within max_angle_deg of
 * @p hint (a unit vector), or zero when there is none. @p mono8 is the image of the pixel.
 */
Eigen::Vector2d straightEdgeDirection(const cv::Mat& mono8, const cv::Point2f& px,
                                      const Eigen::Vector2d& hint, const StraightEdgeOptions& options);

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
