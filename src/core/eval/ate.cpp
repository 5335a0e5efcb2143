#include "dynamic_fusion_slam/core/eval/ate.h"

#include "dynamic_fusion_slam/core/eval/quantile.h"

#include <algorithm>
#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

ErrorStats computeStats(const std::vector<double>& values) {
  ErrorStats s;
  std::vector<double> v;
  v.reserve(values.size());
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  if (v.empty()) return s;
  s.count = v.size();
  const double n = static_cast<double>(v.size());
  double sum = 0.0;
  double sum_sq = 0.0;
  for (double x : v) {
    sum += x;
    sum_sq += x * x;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0.0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(var / n);
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = quantileOfSorted(v, 0.5);
  return s;
}

double rotationAngle(const Mat3& R) {
  // atan2(|axis|, cos) is accurate over the whole range, unlike acos((tr - 1) / 2) near 0.
  const Vec3 axis(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double c = 0.5 * (R.trace() - 1.0);
  const double s = 0.5 * axis.norm();
  return std::atan2(s, c);
}

AteResult computeAte(const Trajectory& gt, const Trajectory& est, const Alignment& alignment) {
  AteResult r;
  if (gt.size() != est.size()) {
    r.error = "ATE: trajectories differ in length";
    return r;
  }
  if (gt.empty()) {
    r.error = "ATE: no matched poses";
    return r;
  }
  if (!alignment.ok) {
    r.error = "ATE: alignment failed: " + alignment.error;
    return r;
  }
  constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
  r.translation_errors.resize(gt.size());
  r.rotation_errors_deg.resize(gt.size());
  for (std::size_t k = 0; k < gt.size(); ++k) {
    const Pose3 aligned = alignment.apply(est[k].pose);
    r.translation_errors[k] = (gt[k].pose.translation() - aligned.translation()).norm();
    const Mat3 dR = gt[k].pose.linear().transpose() * aligned.linear();
    r.rotation_errors_deg[k] = rotationAngle(dR) * kRadToDeg;
  }
  r.translation = computeStats(r.translation_errors);
  r.rotation_deg = computeStats(r.rotation_errors_deg);
  r.ok = true;
  return r;
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
