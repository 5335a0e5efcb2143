#include "dynamic_fusion_slam/core/fusion/odometry_buffer.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {
namespace {

/// The part f in [0, 1] of an increment (starting at its start).
Pose3 scalePose(const Pose3& T, double f) {
  Pose3 out = Pose3::Identity();
  out.linear() = expSO3(f * logSO3(T.linear()));
  out.translation() = f * T.translation();
  return out;
}

}  // namespace

Mat6 adjointSE3(const Pose3& T) {
  Mat6 A = Mat6::Zero();
  const Mat3 R = T.linear();
  A.topLeftCorner<3, 3>() = R;
  A.topRightCorner<3, 3>() = skew(T.translation()) * R;
  A.bottomRightCorner<3, 3>() = R;
  return A;
}

bool OdometryBuffer::add(const SensorMeasurement& m) {
  if (m.absolute || !(m.t_end > m.t_start) || !std::isfinite(m.t_start) ||
      !std::isfinite(m.t_end) || !m.pose.matrix().allFinite() || !m.covariance.allFinite()) {
    return false;
  }
  if (!increments_.empty() && m.t_start < increments_.back().t_end - 1e-6) return false;
  increments_.push_back(m);
  while (!increments_.empty() && increments_.front().t_end < m.t_end - keep_) {
    increments_.pop_front();
  }
  return true;
}

double OdometryBuffer::coveredUntil() const {
  return increments_.empty() ? -std::numeric_limits<double>::infinity() : increments_.back().t_end;
}

double OdometryBuffer::coveredFrom() const {
  return increments_.empty() ? std::numeric_limits<double>::infinity()
                             : increments_.front().t_start;
}

bool OdometryBuffer::compose(double t0, double t1, SensorMeasurement* out) const {
  if (!(t1 > t0) || increments_.empty()) return false;
  constexpr double kTol = 1e-6;
  if (coveredFrom() > t0 + kTol || coveredUntil() < t1 - kTol) return false;
  Pose3 Z = Pose3::Identity();
  Mat6 cov = Mat6::Zero();
  double covered_until = t0;
  bool any = false;
  int dropouts = 0;
  QualityFigures quality;
  for (const auto& inc : increments_) {
    if (inc.t_end <= t0 + kTol) continue;
    if (inc.t_start >= t1 - kTol) break;
    if (inc.t_start - covered_until > max_gap_) return false;
    const double a = std::max(inc.t_start, t0);
    const double b = std::min(inc.t_end, t1);
    const double span = inc.t_end - inc.t_start;
    // Cut [a, b] out of the increment: T(s->a)^-1 T(s->b), interpolated.
    const Pose3 to_a = scalePose(inc.pose, (a - inc.t_start) / span);
    const Pose3 to_b = scalePose(inc.pose, (b - inc.t_start) / span);
    const Pose3 part = to_a.inverse() * to_b;
    const double f = (b - a) / span;
    const Mat6 A = adjointSE3(part.inverse());
    cov = A * cov * A.transpose() + f * inc.covariance;
    Z = Z * part;
    covered_until = b;
    dropouts += inc.quality.dropout_count;
    quality = inc.quality;
    if (!any) {
      out->sensor_id = inc.sensor_id;
      out->kind = inc.kind;
    }
    any = true;
  }
  if (!any || t1 - covered_until > max_gap_) return false;
  out->t_start = t0;
  out->t_end = t1;
  out->absolute = false;
  out->valid = true;
  out->pose = Z;
  out->pose.linear() = Eigen::Quaterniond(Z.linear()).normalized().toRotationMatrix();
  out->covariance = 0.5 * (cov + cov.transpose());
  out->quality = quality;
  out->quality.dropout_count = dropouts;
  return true;
}

void OdometryBuffer::trimBefore(double t) {
  while (!increments_.empty() && increments_.front().t_end < t) increments_.pop_front();
}

}  // namespace core
}  // namespace dynamic_fusion_slam
