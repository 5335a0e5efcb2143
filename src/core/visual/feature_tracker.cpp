#include "dynamic_fusion_slam/core/visual/feature_tracker.h"

#include <opencv2/features2d.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_set>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

std::string FeatureTrackerOptions::validate() const {
  std::ostringstream os;
  if (grid_rows < 1 || grid_cols < 1) os << "grid_rows/grid_cols must be >= 1; ";
  if (max_per_cell < 1) os << "max_per_cell must be >= 1; ";
  if (fast_threshold < 1 || fast_threshold > 255) os << "fast_threshold must be in [1,255]; ";
  if (min_fast_threshold < 1 || min_fast_threshold > fast_threshold)
    os << "min_fast_threshold must be in [1, fast_threshold]; ";
  if (!(min_distance_px >= 0.0)) os << "min_distance_px must be >= 0; ";
  if (border_px < 0) os << "border_px must be >= 0; ";
  if (klt_window < 5 || klt_window % 2 == 0) os << "klt_window must be odd and >= 5; ";
  if (klt_levels < 0 || klt_levels > 6) os << "klt_levels must be in [0,6]; ";
  if (klt_iterations < 1) os << "klt_iterations must be >= 1; ";
  if (!(klt_epsilon > 0.0)) os << "klt_epsilon must be > 0; ";
  if (!(fb_threshold_px > 0.0)) os << "fb_threshold_px must be > 0; ";
  return os.str();
}

Pyramid buildPyramid(const cv::Mat& mono8, int window, int levels) {
  Pyramid p;
  if (mono8.empty()) return p;
  cv::buildOpticalFlowPyramid(mono8, p.levels, cv::Size(window, window), levels, true);
  p.size = mono8.size();
  return p;
}

int FeatureTracker::track(const Pyramid& pyr) {
  tracked_count_ = 0;
  if (previous_.empty() || previous_.size != pyr.size || tracks_.empty()) {
    if (!previous_.empty() && previous_.size != pyr.size) tracks_.clear();
    for (Track& t : tracks_) t.prev_pt = t.pt;
    previous_ = pyr;
    return 0;
  }
  std::vector<cv::Point2f> prev = points(), cur = prev, back = prev;
  std::vector<uchar> st_f, st_b;
  std::vector<float> err;
  const cv::Size win(options_.klt_window, options_.klt_window);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                              options_.klt_iterations, options_.klt_epsilon);
  cv::calcOpticalFlowPyrLK(previous_.levels, pyr.levels, prev, cur, st_f, err, win,
                           options_.klt_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  back = prev;
  cv::calcOpticalFlowPyrLK(pyr.levels, previous_.levels, cur, back, st_b, err, win,
                           options_.klt_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  const float b = static_cast<float>(options_.border_px);
  const float fb2 = static_cast<float>(options_.fb_threshold_px * options_.fb_threshold_px);
  std::vector<Track> kept;
  kept.reserve(tracks_.size());
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (!st_f[i] || !st_b[i]) continue;
    const cv::Point2f d = back[i] - prev[i];
    if (d.dot(d) > fb2) continue;
    const cv::Point2f& p = cur[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || p.x < b || p.y < b ||
        p.x > pyr.size.width - 1 - b || p.y > pyr.size.height - 1 - b)
      continue;
    Track t = tracks_[i];
    t.prev_pt = t.pt;
    t.pt = p;
    ++t.age;
    kept.push_back(t);
  }
  tracks_.swap(kept);
  previous_ = pyr;
  tracked_count_ = static_cast<int>(tracks_.size());
  return tracked_count_;
}

int FeatureTracker::detect(const cv::Mat& mono8) {
  if (mono8.empty() || mono8.type() != CV_8UC1) return 0;
  const int rows = options_.grid_rows, cols = options_.grid_cols;
  const double cw = static_cast<double>(mono8.cols) / cols;
  const double ch = static_cast<double>(mono8.rows) / rows;
  std::vector<int> count(static_cast<std::size_t>(rows * cols), 0);
  auto cellOf = [&](const cv::Point2f& p) {
    const int c = std::min(cols - 1, std::max(0, static_cast<int>(p.x / cw)));
    const int r = std::min(rows - 1, std::max(0, static_cast<int>(p.y / ch)));
    return r * cols + c;
  };
  // Occupancy mask for the minimum distance.
  const int md = static_cast<int>(std::ceil(options_.min_distance_px));
  const int bin = std::max(1, md);
  const int bcols = mono8.cols / bin + 1, brows = mono8.rows / bin + 1;
  std::vector<std::vector<cv::Point2f>> bins(static_cast<std::size_t>(bcols * brows));
  auto binIndex = [&](const cv::Point2f& p) {
    return std::min(brows - 1, std::max(0, static_cast<int>(p.y) / bin)) * bcols +
           std::min(bcols - 1, std::max(0, static_cast<int>(p.x) / bin));
  };
  const float md2 = static_cast<float>(options_.min_distance_px * options_.min_distance_px);
  auto farEnough = [&](const cv::Point2f& p) {
    const int bx = static_cast<int>(p.x) / bin, by = static_cast<int>(p.y) / bin;
    for (int y = std::max(0, by - 1); y <= std::min(brows - 1, by + 1); ++y)
      for (int x = std::max(0, bx - 1); x <= std::min(bcols - 1, bx + 1); ++x)
        for (const cv::Point2f& q : bins[static_cast<std::size_t>(y * bcols + x)]) {
          const cv::Point2f d = p - q;
          if (d.dot(d) < md2) return false;
        }
    return true;
  };
  for (const Track& t : tracks_) {
    ++count[static_cast<std::size_t>(cellOf(t.pt))];
    bins[static_cast<std::size_t>(binIndex(t.pt))].push_back(t.pt);
  }

  const int b = options_.border_px;
  const cv::Rect roi(b, b, mono8.cols - 2 * b, mono8.rows - 2 * b);
  if (roi.width < 8 || roi.height < 8) return 0;
  std::vector<cv::KeyPoint> kps;
  cv::FAST(mono8(roi), kps, options_.min_fast_threshold, true);
  // Strongest first, then fill cells.
  std::sort(kps.begin(), kps.end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& c) { return a.response > c.response; });
  std::vector<bool> cell_had_strong(static_cast<std::size_t>(rows * cols), false);
  for (const cv::KeyPoint& k : kps)
    if (k.response >= options_.fast_threshold)
      cell_had_strong[static_cast<std::size_t>(cellOf(k.pt + cv::Point2f(b, b)))] = true;
  int added = 0;
  for (const cv::KeyPoint& k : kps) {
    const cv::Point2f p = k.pt + cv::Point2f(static_cast<float>(b), static_cast<float>(b));
    const int cell = cellOf(p);
    // Weak corners only in cells without a strong one (low-texture areas).
    if (k.response < options_.fast_threshold && cell_had_strong[static_cast<std::size_t>(cell)])
      continue;
    if (count[static_cast<std::size_t>(cell)] >= options_.max_per_cell) continue;
    if (!farEnough(p)) continue;
    Track t;
    t.id = next_id_++;
    t.pt = t.prev_pt = p;
    t.age = 0;
    tracks_.push_back(t);
    ++count[static_cast<std::size_t>(cell)];
    bins[static_cast<std::size_t>(binIndex(p))].push_back(p);
    ++added;
  }
  return added;
}

void FeatureTracker::remove(const std::vector<std::int64_t>& ids) {
  if (ids.empty()) return;
  const std::unordered_set<std::int64_t> drop(ids.begin(), ids.end());
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) { return drop.count(t.id) > 0; }),
                tracks_.end());
}

void FeatureTracker::reset() {
  tracks_.clear();
  previous_ = Pyramid();
  tracked_count_ = 0;
}

std::vector<cv::Point2f> FeatureTracker::points() const {
  std::vector<cv::Point2f> p;
  p.reserve(tracks_.size());
  for (const Track& t : tracks_) p.push_back(t.pt);
  return p;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
