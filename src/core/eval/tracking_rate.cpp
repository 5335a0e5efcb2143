#include "dynamic_fusion_slam/core/eval/tracking_rate.h"

#include "dynamic_fusion_slam/core/eval/association.h"

#include <algorithm>
#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

std::string TrackingOptions::validate() const {
  if (!(max_dt >= 0.0) || !std::isfinite(max_dt)) return "max_dt must be finite and >= 0";
  if (!std::isfinite(time_offset)) return "time_offset must be finite";
  if (!(gap_threshold > 0.0) || !std::isfinite(gap_threshold)) {
    return "gap_threshold must be finite and > 0";
  }
  if (std::isnan(t_begin) || std::isnan(t_end)) return "t_begin/t_end must not be NaN";
  return "";
}

std::vector<double> stampsOf(const Trajectory& trajectory) {
  std::vector<double> s(trajectory.size());
  for (std::size_t i = 0; i < trajectory.size(); ++i) s[i] = trajectory[i].t;
  return s;
}

TrackingResult trackingRate(const std::vector<double>& gt_stamps,
                            const std::vector<double>& est_stamps, const std::vector<bool>& lost,
                            const TrackingOptions& options) {
  TrackingResult r;
  const std::string bad = options.validate();
  if (!bad.empty()) {
    r.error = "tracking rate: invalid options: " + bad;
    return r;
  }
  if (gt_stamps.empty()) {
    r.error = "tracking rate: ground truth is empty";
    return r;
  }
  for (std::size_t i = 1; i < gt_stamps.size(); ++i) {
    if (!(gt_stamps[i] > gt_stamps[i - 1])) {
      r.error = "tracking rate: ground-truth stamps are not strictly increasing";
      return r;
    }
  }
  if (!lost.empty() && lost.size() != est_stamps.size()) {
    r.error = "tracking rate: lost flags do not match the estimates";
    return r;
  }
  r.span_begin = std::max(gt_stamps.front(), options.t_begin);
  r.span_end = std::min(gt_stamps.back(), options.t_end);
  r.span = r.span_end - r.span_begin;
  if (!(r.span > 0.0)) {
    r.error = "tracking rate: empty evaluation span";
    return r;
  }
  std::vector<double> valid;
  valid.reserve(est_stamps.size());
  for (std::size_t k = 0; k < est_stamps.size(); ++k) {
    if (!lost.empty() && lost[k]) continue;
    const double t = est_stamps[k] + options.time_offset;
    if (!std::isfinite(t) || t < r.span_begin || t > r.span_end) continue;
    const std::size_t g = nearestIndex(gt_stamps, t);
    if (std::abs(gt_stamps[g] - t) > options.max_dt) continue;
    valid.push_back(t);
  }
  std::sort(valid.begin(), valid.end());
  r.valid_estimates = valid.size();
  double prev = r.span_begin;
  auto gap = [&](double until) {
    const double g = until - prev;
    if (g > options.gap_threshold) {
      r.lost_time += g;
      ++r.lost_gaps;
    }
    prev = until;
  };
  if (valid.empty()) {
    r.lost_time = r.span;
    r.lost_gaps = 1;
  } else {
    for (double t : valid) gap(t);
    gap(r.span_end);
  }
  r.rate = std::min(1.0, std::max(0.0, 1.0 - r.lost_time / r.span));
  r.ok = true;
  return r;
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
