#include "dynamic_fusion_slam/core/lidar/deskew.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

namespace {
constexpr int kSamples = 65;  // table resolution: duration / 64 (1.6 ms for 10 Hz)
}

Pose3 scaleMotion(const Pose3& T, double s) {
  Pose3 out = Pose3::Identity();
  out.linear() = expSO3(s * logSO3(T.linear()));
  out.translation() = s * T.translation();
  return out;
}

SweepMotion::SweepMotion() = default;

SweepMotion SweepMotion::fromTable(const std::vector<double>& taus, const std::vector<Mat3>& R_start_tau,
                                   const Vec3& translation, double duration) {
  SweepMotion m;
  m.identity_ = false;
  m.duration_ = duration;
  m.T_start_end_ = Pose3::Identity();
  m.T_start_end_.linear() = R_start_tau.back();
  m.T_start_end_.translation() = translation;
  const Pose3 T_end_start = m.T_start_end_.inverse();
  m.R_end_tau_.resize(taus.size());
  m.t_end_tau_.resize(taus.size());
  for (std::size_t k = 0; k < taus.size(); ++k) {
    Pose3 T_start_tau = Pose3::Identity();
    T_start_tau.linear() = R_start_tau[k];
    T_start_tau.translation() = (duration > 0 ? taus[k] / duration : 0.0) * translation;
    const Pose3 T = T_end_start * T_start_tau;
    m.R_end_tau_[k] = T.linear().cast<float>();
    m.t_end_tau_[k] = T.translation().cast<float>();
  }
  return m;
}

SweepMotion SweepMotion::constantVelocity(const Pose3& T_start_end, double duration) {
  if (!(duration > 0.0) || !T_start_end.matrix().allFinite()) return SweepMotion();
  const Vec3 w = logSO3(T_start_end.linear());
  std::vector<double> taus(kSamples);
  std::vector<Mat3> R(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    const double s = static_cast<double>(k) / (kSamples - 1);
    taus[k] = s * duration;
    R[k] = expSO3(s * w);
  }
  return fromTable(taus, R, T_start_end.translation(), duration);
}

bool SweepMotion::fromImu(const std::vector<ImuSample>& imu, double t_start, double duration,
                          const Mat3& R_lidar_imu, const Vec3& translation_start_end, SweepMotion* out,
                          std::string* why) {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(duration > 0.0) || !std::isfinite(t_start)) return fail("sweep has no duration");
  if (!translation_start_end.allFinite()) return fail("non-finite translation");
  std::vector<const ImuSample*> s;
  s.reserve(imu.size());
  for (const auto& x : imu) {
    if (!std::isfinite(x.t) || !x.gyro.allFinite()) continue;
    if (!s.empty() && !(x.t > s.back()->t)) return fail("IMU stamps not strictly increasing");
    s.push_back(&x);
  }
  if (s.size() < 2) return fail("fewer than 2 finite IMU samples");
  const double t_end = t_start + duration;
  const double margin = 0.5 * duration;
  if (s.front()->t > t_end || s.back()->t < t_start || s.front()->t > t_start + margin ||
      s.back()->t < t_end - margin) {
    return fail("IMU samples do not cover the sweep");
  }
  // Gyro rate at time t, linear between samples, held beyond the ends.
  std::size_t cursor = 0;
  auto rate = [&](double t) -> Vec3 {
    if (t <= s.front()->t) return s.front()->gyro;
    if (t >= s.back()->t) return s.back()->gyro;
    while (cursor + 1 < s.size() && s[cursor + 1]->t < t) ++cursor;
    while (cursor > 0 && s[cursor]->t > t) --cursor;
    const ImuSample& a = *s[cursor];
    const ImuSample& b = *s[cursor + 1];
    const double f = (t - a.t) / (b.t - a.t);
    return (1.0 - f) * a.gyro + f * b.gyro;
  };
  std::vector<double> taus(kSamples);
  std::vector<Mat3> R(kSamples);
  R[0] = Mat3::Identity();
  taus[0] = 0.0;
  const double dt = duration / (kSamples - 1);
  for (int k = 1; k < kSamples; ++k) {
    taus[k] = k * dt;
    const Vec3 w = R_lidar_imu * rate(t_start + (k - 0.5) * dt);
    R[k] = R[k - 1] * expSO3(w * dt);
  }
  *out = fromTable(taus, R, translation_start_end, duration);
  return true;
}

Pose3 SweepMotion::endFromTime(double tau) const {
  if (identity_ || R_end_tau_.empty()) return Pose3::Identity();
  const double f = std::clamp(tau / duration_, 0.0, 1.0) * (kSamples - 1);
  const int i = std::min(static_cast<int>(f), kSamples - 2);
  const float a = static_cast<float>(f - i);
  Pose3 T = Pose3::Identity();
  Mat3 R = ((1.f - a) * R_end_tau_[i] + a * R_end_tau_[i + 1]).cast<double>();
  Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);  // re-orthonormalise
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = ((1.f - a) * t_end_tau_[i] + a * t_end_tau_[i + 1]).cast<double>();
  return T;
}

void deskewToEnd(OrganizedScan* scan, const SweepMotion& motion) {
  if (motion.isIdentity()) return;
  const float inv_dur = static_cast<float>(1.0 / motion.duration());
  for (auto& ring : scan->rings) {
    for (auto& p : ring) {
      const float f = std::clamp(p.time * inv_dur, 0.f, 1.f) * (kSamples - 1);
      const int i = std::min(static_cast<int>(f), kSamples - 2);
      const float a = f - static_cast<float>(i);
      // Linear blend of two rotations 1.6 ms apart: orthonormality error ~ (w dt)^2 / 8.
      const Eigen::Matrix3f R = (1.f - a) * motion.R_end_tau_[i] + a * motion.R_end_tau_[i + 1];
      const Eigen::Vector3f t = (1.f - a) * motion.t_end_tau_[i] + a * motion.t_end_tau_[i + 1];
      const Eigen::Vector3f q = R * Eigen::Vector3f(p.x, p.y, p.z) + t;
      p.x = q.x();
      p.y = q.y();
      p.z = q.z();
    }
  }
}

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
