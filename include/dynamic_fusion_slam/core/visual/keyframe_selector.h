/**
 * @file keyframe_selector.h
 * @brief When the current frame should become the new keyframe (the frame whose triangulated
 * features the following frames are registered against): enough parallax since the keyframe,
 * or too few of the keyframe's landmarks still tracked.
 */
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

/// Tunables of the keyframe decision.
struct KeyframeSelectorOptions {
  double min_parallax_px = 20.0;    ///< median image displacement since the keyframe [px]
  double min_tracked_share = 0.6;   ///< share of the keyframe's landmarks still tracked+inlier
  int min_landmarks = 40;           ///< fewer landmarks tracked: new keyframe
  double max_interval_s = 2.0;      ///< at the latest after this long [s]
  std::string validate() const;
};

/// Why a keyframe was (not) taken.
struct KeyframeDecision {
  bool new_keyframe = false;
  double median_parallax_px = 0.0;
  double tracked_share = 0.0;
  std::string reason;               ///< which criterion fired (empty if none)
};

/// Stateless decision from the landmark observations at the keyframe and now.
class KeyframeSelector {
 public:
  explicit KeyframeSelector(const KeyframeSelectorOptions& options = KeyframeSelectorOptions())
      : options_(options) {}
  /**
   * @param at_keyframe  pixel of each still tracked inlier landmark in the keyframe [px]
   * @param now          the same landmarks now [px] (same order and size)
   * @param keyframe_landmarks landmarks the keyframe started with
   * @param dt_s         time since the keyframe [s]
   */
  KeyframeDecision decide(const std::vector<cv::Point2f>& at_keyframe,
                          const std::vector<cv::Point2f>& now, int keyframe_landmarks,
                          double dt_s) const;
  const KeyframeSelectorOptions& options() const { return options_; }

 private:
  KeyframeSelectorOptions options_;
};

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
