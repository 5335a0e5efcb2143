/**
 * @file feature_tracker.h
 * @brief Grid-bucketed FAST detection and pyramidal KLT tracking with a forward-backward check.
 *
 * Pixels are in the (rectified) image handed in, (u right, v down). Each feature carries an id
 * unique over the tracker's life and its age (number of frames it was tracked through).
 */
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

/// Tunables of detection and tracking.
struct FeatureTrackerOptions {
  int grid_rows = 6;               ///< detection grid (cells)
  int grid_cols = 8;
  int max_per_cell = 4;            ///< at most this many features per cell
  int fast_threshold = 12;         ///< FAST intensity threshold
  int min_fast_threshold = 5;      ///< retried in cells that found nothing at fast_threshold
  double min_distance_px = 12.0;   ///< no new feature closer than this to another one
  int border_px = 8;               ///< no features this close to the image border
  int klt_window = 15;             ///< KLT window side [px], odd
  int klt_levels = 3;              ///< pyramid levels above the base
  int klt_iterations = 20;
  double klt_epsilon = 0.01;
  double fb_threshold_px = 0.7;    ///< max forward-backward distance of a kept track [px]
  std::string validate() const;
};

/// One feature in the current frame.
struct Track {
  std::int64_t id = -1;            ///< unique id
  cv::Point2f pt;                  ///< position in the current frame [px]
  cv::Point2f prev_pt;             ///< position in the previous frame (== pt when new)
  int age = 0;                     ///< frames tracked (0 = detected in this frame)
};

/// An image pyramid (with derivatives) built once per frame and used by both KLT directions.
struct Pyramid {
  std::vector<cv::Mat> levels;
  cv::Size size;
  bool empty() const { return levels.empty(); }
};

/// Builds the KLT pyramid (cv::buildOpticalFlowPyramid) of an 8-bit mono image.
Pyramid buildPyramid(const cv::Mat& mono8, int window, int levels);

/**
 * Frame-to-frame tracker. Usage per frame: track(pyr) moves the features of the previous frame
 * into this one (losing those failing the forward-backward check or leaving the image); then
 * optionally detect(image) tops up empty grid cells.
 */
class FeatureTracker {
 public:
  explicit FeatureTracker(const FeatureTrackerOptions& options = FeatureTrackerOptions())
      : options_(options) {}

  /// Tracks the current features from the previous pyramid into `pyr`; returns how many
  /// survived. The first call (no previous frame) only stores the pyramid.
  int track(const Pyramid& pyr);
  /// Adds FAST features in grid cells below their cap, away from existing ones; returns how
  /// many were added. `image` is the base level of the pyramid last passed to track().
  int detect(const cv::Mat& mono8);
  /// Drops features by id (e.g. outliers of the motion estimate).
  void remove(const std::vector<std::int64_t>& ids);
  /// Forget everything except the id counter.
  void reset();

  const std::vector<Track>& tracks() const { return tracks_; }
  std::vector<cv::Point2f> points() const;
  /// Number of features carried over from the previous frame in the last track() call.
  int trackedCount() const { return tracked_count_; }
  const FeatureTrackerOptions& options() const { return options_; }

 private:
  FeatureTrackerOptions options_;
  std::vector<Track> tracks_;
  Pyramid previous_;
  std::int64_t next_id_ = 0;
  int tracked_count_ = 0;
};

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
