#include "dynamic_fusion_slam/core/visual/keyframe_selector.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

std::string KeyframeSelectorOptions::validate() const {
  std::ostringstream os;
  if (!(min_parallax_px > 0.0)) os << "min_parallax_px must be > 0; ";
  if (!(min_tracked_share >= 0.0 && min_tracked_share <= 1.0))
    os << "min_tracked_share must be in [0,1]; ";
  if (min_landmarks < 6) os << "min_landmarks must be >= 6; ";
  if (!(max_interval_s > 0.0)) os << "max_interval_s must be > 0; ";
  return os.str();
}

KeyframeDecision KeyframeSelector::decide(const std::vector<cv::Point2f>& at_keyframe,
                                          const std::vector<cv::Point2f>& now,
                                          int keyframe_landmarks, double dt_s) const {
  KeyframeDecision d;
  const std::size_t n = std::min(at_keyframe.size(), now.size());
  if (n > 0) {
    std::vector<double> disp(n);
    for (std::size_t i = 0; i < n; ++i) {
      const cv::Point2f v = now[i] - at_keyframe[i];
      disp[i] = std::sqrt(static_cast<double>(v.dot(v)));
    }
    std::nth_element(disp.begin(), disp.begin() + n / 2, disp.end());
    d.median_parallax_px = disp[n / 2];
  }
  d.tracked_share =
      keyframe_landmarks > 0 ? static_cast<double>(n) / keyframe_landmarks : 0.0;
  std::ostringstream why;
  if (d.median_parallax_px >= options_.min_parallax_px) why << "parallax; ";
  if (d.tracked_share < options_.min_tracked_share) why << "tracked share; ";
  if (static_cast<int>(n) < options_.min_landmarks) why << "few landmarks; ";
  if (!(dt_s < options_.max_interval_s)) why << "interval; ";
  d.reason = why.str();
  d.new_keyframe = !d.reason.empty();
  return d;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
