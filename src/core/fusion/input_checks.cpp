#include "dynamic_fusion_slam/core/fusion/input_checks.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {

const char* inputVerdictName(InputVerdict v) {
  switch (v) {
    case InputVerdict::Ok: return "ok";
    case InputVerdict::NonFinite: return "non_finite";
    case InputVerdict::BadCovariance: return "bad_covariance";
    case InputVerdict::BadInterval: return "bad_interval";
    case InputVerdict::OutOfOrder: return "out_of_order";
    case InputVerdict::Duplicate: return "duplicate";
    case InputVerdict::Absurd: return "absurd";
  }
  return "unknown";
}

InputVerdict checkImuSample(const ImuSample& s, double max_rate, double max_accel) {
  if (!std::isfinite(s.t) || !s.gyro.allFinite() || !s.accel.allFinite()) {
    return InputVerdict::NonFinite;
  }
  if (s.gyro.norm() > max_rate || s.accel.norm() > max_accel) return InputVerdict::Absurd;
  return InputVerdict::Ok;
}

bool isValidCovariance(const Mat6& cov) {
  if (!cov.allFinite()) return false;
  const double scale = std::max(cov.cwiseAbs().maxCoeff(), 1e-300);
  if ((cov - cov.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  const Eigen::LLT<Mat6> llt(cov);
  return llt.info() == Eigen::Success && cov.diagonal().minCoeff() > 0.0;
}

InputVerdict checkMeasurement(const SensorMeasurement& m) {
  if (!std::isfinite(m.t_start) || !std::isfinite(m.t_end) || !m.pose.matrix().allFinite()) {
    return InputVerdict::NonFinite;
  }
  if (m.t_end < m.t_start || (!m.absolute && !(m.t_end > m.t_start))) {
    return InputVerdict::BadInterval;
  }
  const Mat3 R = m.pose.linear();
  if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6) {
    return InputVerdict::NonFinite;
  }
  if (!isValidCovariance(m.covariance)) return InputVerdict::BadCovariance;
  return InputVerdict::Ok;
}

InputVerdict StampGuard::accept(const std::string& source, double t) {
  if (!std::isfinite(t)) return InputVerdict::NonFinite;
  auto it = last_.find(source);
  if (it != last_.end()) {
    if (t == it->second) return InputVerdict::Duplicate;
    if (t < it->second) return InputVerdict::OutOfOrder;
    it->second = t;
  } else {
    last_.emplace(source, t);
  }
  return InputVerdict::Ok;
}

double StampGuard::last(const std::string& source) const {
  auto it = last_.find(source);
  return it == last_.end() ? -std::numeric_limits<double>::infinity() : it->second;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
