#include "dynamic_fusion_slam/core/eval/association.h"

#include "dynamic_fusion_slam/core/eval/tum_io.h"

#include <algorithm>
#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

std::string AssociationOptions::validate() const {
  if (!(max_dt >= 0.0) || !std::isfinite(max_dt)) return "max_dt must be finite and >= 0";
  if (!(max_interpolation_gap > 0.0) || !std::isfinite(max_interpolation_gap)) {
    return "max_interpolation_gap must be finite and > 0";
  }
  if (!std::isfinite(time_offset)) return "time_offset must be finite";
  return "";
}

bool isStrictlyIncreasing(const Trajectory& trajectory) {
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    if (!(trajectory[i].t > trajectory[i - 1].t)) return false;
  }
  return true;
}

std::size_t nearestIndex(const std::vector<double>& stamps, double t) {
  const auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  if (it == stamps.begin()) return 0;
  if (it == stamps.end()) return stamps.size() - 1;
  const std::size_t hi = static_cast<std::size_t>(it - stamps.begin());
  return (t - stamps[hi - 1] <= stamps[hi] - t) ? hi - 1 : hi;
}

Pose3 interpolatePose(const StampedPose& a, const StampedPose& b, double t) {
  const double span = b.t - a.t;
  const double u = span > 0.0 ? std::min(1.0, std::max(0.0, (t - a.t) / span)) : 0.0;
  const Eigen::Quaterniond qa(Mat3(a.pose.linear()));
  const Eigen::Quaterniond qb(Mat3(b.pose.linear()));
  Pose3 out = Pose3::Identity();
  out.linear() = qa.slerp(u, qb).normalized().toRotationMatrix();
  out.translation() = (1.0 - u) * a.pose.translation() + u * b.pose.translation();
  return out;
}

Association associate(const Trajectory& gt, const Trajectory& est,
                      const AssociationOptions& options) {
  Association a;
  const std::string bad = options.validate();
  if (!bad.empty()) {
    a.error = "invalid association options: " + bad;
    return a;
  }
  if (gt.empty()) {
    a.error = "ground truth is empty";
    return a;
  }
  if (est.empty()) {
    a.error = "estimate is empty";
    return a;
  }
  if (!isStrictlyIncreasing(gt)) {
    a.error = "ground-truth stamps are not strictly increasing";
    return a;
  }
  if (!isStrictlyIncreasing(est)) {
    a.error = "estimate stamps are not strictly increasing";
    return a;
  }
  std::vector<double> stamps(gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) stamps[i] = gt[i].t;

  for (std::size_t k = 0; k < est.size(); ++k) {
    const double t = est[k].t + options.time_offset;
    StampedPose g;
    g.t = t;
    std::size_t gi = 0;
    bool found = false;
    bool interpolated = false;
    if (options.interpolate) {
      const auto it = std::upper_bound(stamps.begin(), stamps.end(), t);
      if (it != stamps.begin() && it != stamps.end()) {
        const std::size_t hi = static_cast<std::size_t>(it - stamps.begin());
        const std::size_t lo = hi - 1;
        if (stamps[hi] - stamps[lo] <= options.max_interpolation_gap) {
          g.pose = interpolatePose(gt[lo], gt[hi], t);
          gi = lo;
          found = true;
          interpolated = true;
        }
      }
    }
    if (!found) {
      gi = nearestIndex(stamps, t);
      if (std::abs(stamps[gi] - t) <= options.max_dt) {
        g.t = stamps[gi];
        g.pose = gt[gi].pose;
        found = true;
      }
    }
    if (!found) {
      ++a.unmatched;
      continue;
    }
    StampedPose e = est[k];
    e.t = t;
    a.gt.push_back(g);
    a.est.push_back(e);
    a.est_index.push_back(k);
    a.gt_index.push_back(gi);
    if (interpolated) ++a.interpolated;
  }
  if (a.est.empty()) {
    a.error = "no overlap: no estimate within max_dt=" + formatRoundTrip(options.max_dt) +
              " s of a ground-truth stamp (ground truth " + formatRoundTrip(gt.front().t) +
              " .. " + formatRoundTrip(gt.back().t) + ", estimate " +
              formatRoundTrip(est.front().t + options.time_offset) + " .. " +
              formatRoundTrip(est.back().t + options.time_offset) + ")";
    return a;
  }
  a.ok = true;
  return a;
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
