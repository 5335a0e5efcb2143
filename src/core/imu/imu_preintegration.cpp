#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {

namespace {

void setWhy(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
}

ImuSample interpolate(const ImuSample& a, const ImuSample& b, double t) {
  ImuSample s;
  s.t = t;
  const double span = b.t - a.t;
  const double u = span > 0.0 ? (t - a.t) / span : 0.0;
  s.gyro = (1.0 - u) * a.gyro + u * b.gyro;
  s.accel = (1.0 - u) * a.accel + u * b.accel;
  return s;
}

Mat3 orthonormalised(const Mat3& R) { return Eigen::Quaterniond(R).normalized().toRotationMatrix(); }

}  // namespace

Mat3 rightJacobianSO3(const Vec3& w) {
  const double theta = w.norm();
  const Mat3 W = skew(w);
  if (theta < 1e-6) return Mat3::Identity() - 0.5 * W + W * W / 6.0;
  const double t2 = theta * theta;
  return Mat3::Identity() - (1.0 - std::cos(theta)) / t2 * W +
         (theta - std::sin(theta)) / (t2 * theta) * W * W;
}

Mat3 rightJacobianInverseSO3(const Vec3& w) {
  const double theta = w.norm();
  const Mat3 W = skew(w);
  if (theta < 1e-6) return Mat3::Identity() + 0.5 * W + W * W / 12.0;
  const double c = 1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Mat3::Identity() + 0.5 * W + c * W * W;
}

std::string PreintegrationOptions::validate() const {
  std::ostringstream err;
  auto positive = [&err](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0)) err << name << " must be finite and > 0 (is " << v << "); ";
  };
  auto nonNegative = [&err](double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0.0)) err << name << " must be finite and >= 0 (is " << v << "); ";
  };
  nonNegative(gyro_noise_density, "gyro_noise_density");
  nonNegative(accel_noise_density, "accel_noise_density");
  nonNegative(gyro_random_walk, "gyro_random_walk");
  nonNegative(accel_random_walk, "accel_random_walk");
  positive(max_sample_interval, "max_sample_interval");
  positive(max_rate, "max_rate");
  positive(max_accel, "max_accel");
  if (!gravity.allFinite()) err << "gravity must be finite; ";
  return err.str();
}

std::vector<ImuSample> sliceImuSamples(const std::vector<ImuSample>& samples, double t0, double t1,
                                       double max_interval) {
  std::vector<ImuSample> out;
  if (!(std::isfinite(t0) && std::isfinite(t1) && t1 > t0) || samples.size() < 2) return out;
  // Linear scans: robust to (and never undefined on) out-of-order buffers.
  long lo = -1;
  long hi = -1;
  const long n = static_cast<long>(samples.size());
  for (long k = 0; k < n; ++k) {
    if (samples[k].t <= t0) lo = k;
    if (hi < 0 && samples[k].t >= t1) hi = k;
  }
  if (lo < 0 || hi < 0 || hi <= lo) return out;
  if (max_interval > 0.0) {
    for (long k = lo + 1; k <= hi; ++k) {
      if (samples[k].t - samples[k - 1].t > max_interval) return out;
    }
  }
  out.reserve(static_cast<std::size_t>(hi - lo + 1));
  out.push_back(samples[lo].t == t0 || lo + 1 >= n ? samples[lo]
                                                   : interpolate(samples[lo], samples[lo + 1], t0));
  out.front().t = t0;
  for (long k = lo + 1; k < hi; ++k) {
    if (samples[k].t > t0 && samples[k].t < t1) out.push_back(samples[k]);
  }
  out.push_back(samples[hi].t == t1 ? samples[hi] : interpolate(samples[hi - 1], samples[hi], t1));
  out.back().t = t1;
  return out;
}

ImuPreintegration::ImuPreintegration(const PreintegrationOptions& options, const Vec3& gyro_bias,
                                     const Vec3& accel_bias)
    : options_(options) {
  reset(gyro_bias, accel_bias);
}

void ImuPreintegration::reset(const Vec3& gyro_bias, const Vec3& accel_bias) {
  bg_ = gyro_bias.allFinite() ? gyro_bias : Vec3::Zero();
  ba_ = accel_bias.allFinite() ? accel_bias : Vec3::Zero();
  dt_ = 0.0;
  count_ = 0;
  dR_.setIdentity();
  dv_.setZero();
  dp_.setZero();
  cov_.setZero();
  jac_.setZero();
  measurements_.clear();
}

bool ImuPreintegration::check(const Vec3& gyro, const Vec3& accel, double dt,
                              std::string* why) const {
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    setWhy(why, "non-positive or non-finite sample interval");
    return false;
  }
  if (dt > options_.max_sample_interval) {
    std::ostringstream s;
    s << "IMU gap: sample interval " << dt << " s > max_sample_interval "
      << options_.max_sample_interval << " s";
    setWhy(why, s.str());
    return false;
  }
  if (!gyro.allFinite() || !accel.allFinite()) {
    setWhy(why, "non-finite IMU sample");
    return false;
  }
  if (gyro.norm() > options_.max_rate || accel.norm() > options_.max_accel) {
    setWhy(why, "implausible IMU sample (rate or specific force above the limits)");
    return false;
  }
  return true;
}

void ImuPreintegration::step(const Vec3& gyro, const Vec3& accel, double dt) {
  const Vec3 w = gyro - bg_;
  const Vec3 a = accel - ba_;
  const Vec3 theta = w * dt;
  const Mat3 E = expSO3(theta);
  const Mat3 Eh = expSO3(0.5 * theta);
  const Mat3 Rmid = dR_ * Eh;
  const Mat3 Jr = rightJacobianSO3(theta);
  const Mat3 Jrh = rightJacobianSO3(0.5 * theta);
  const Mat3 M = -Rmid * skew(a);
  const double dt2 = dt * dt;

  // Error transition A (9x9, order p, phi, v) and noise input B (9x6, gyro then accel noise).
  Mat9 A = Mat9::Identity();
  A.block<3, 3>(kErrP, kErrR) = 0.5 * dt2 * M * Eh.transpose();
  A.block<3, 3>(kErrP, kErrV) = dt * Mat3::Identity();
  A.block<3, 3>(kErrR, kErrR) = E.transpose();
  A.block<3, 3>(kErrV, kErrR) = dt * M * Eh.transpose();
  Eigen::Matrix<double, 9, 6> B = Eigen::Matrix<double, 9, 6>::Zero();
  B.block<3, 3>(kErrP, 0) = 0.25 * dt2 * dt * M * Jrh;
  B.block<3, 3>(kErrP, 3) = 0.5 * dt2 * Rmid;
  B.block<3, 3>(kErrR, 0) = dt * Jr;
  B.block<3, 3>(kErrV, 0) = 0.5 * dt2 * M * Jrh;
  B.block<3, 3>(kErrV, 3) = dt * Rmid;

  // Covariance of (delta errors, bias drifts): F = [A -B; 0 I], cov = [C D; D^T E], in blocks.
  const double qg = options_.gyro_noise_density * options_.gyro_noise_density / dt;
  const double qa = options_.accel_noise_density * options_.accel_noise_density / dt;
  const Mat9 Cc = cov_.topLeftCorner<9, 9>();
  const Eigen::Matrix<double, 9, 6> Dc = cov_.topRightCorner<9, 6>();
  const Eigen::Matrix<double, 6, 6> Ec = cov_.bottomRightCorner<6, 6>();
  const Eigen::Matrix<double, 9, 6> AD_BE = A * Dc - B * Ec;  // new top-right block
  // A C A^T - A D B^T - B D^T A^T + B E B^T + noise.
  Mat9 C_new = A * Cc * A.transpose();
  const Mat9 ADBt = A * Dc * B.transpose();
  C_new -= ADBt + ADBt.transpose();
  C_new += B * Ec * B.transpose();
  C_new.noalias() += B.leftCols<3>() * B.leftCols<3>().transpose() * qg +
                     B.rightCols<3>() * B.rightCols<3>().transpose() * qa;
  cov_.topLeftCorner<9, 9>() = 0.5 * (C_new + C_new.transpose());
  cov_.topRightCorner<9, 6>() = AD_BE;
  cov_.bottomLeftCorner<6, 9>() = AD_BE.transpose();
  cov_.block<3, 3>(kErrBg, kErrBg).diagonal().array() +=
      options_.gyro_random_walk * options_.gyro_random_walk * dt;
  cov_.block<3, 3>(kErrBa, kErrBa).diagonal().array() +=
      options_.accel_random_walk * options_.accel_random_walk * dt;

  // Bias Jacobians: d/d(bg, ba) enters like -noise.
  jac_ = A * jac_ - B;

  // Mean: position first (old velocity), then velocity, then rotation.
  const Vec3 acc = Rmid * a;
  dp_ += dv_ * dt + 0.5 * acc * dt2;
  dv_ += acc * dt;
  dR_ = orthonormalised(dR_ * E);
  dt_ += dt;
  ++count_;
}

bool ImuPreintegration::integrate(const Vec3& gyro, const Vec3& accel, double dt, std::string* why) {
  if (!check(gyro, accel, dt, why)) return false;
  step(gyro, accel, dt);
  if (options_.keep_measurements) measurements_.push_back({gyro, accel, dt});
  return true;
}

bool ImuPreintegration::integrateSamples(const ImuSample& a, const ImuSample& b, std::string* why) {
  if (!a.gyro.allFinite() || !a.accel.allFinite() || !b.gyro.allFinite() ||
      !b.accel.allFinite() || !std::isfinite(a.t) || !std::isfinite(b.t)) {
    setWhy(why, "non-finite IMU sample");
    return false;
  }
  return integrate(0.5 * (a.gyro + b.gyro), 0.5 * (a.accel + b.accel), b.t - a.t, why);
}

bool ImuPreintegration::integrateInterval(const std::vector<ImuSample>& samples, double t0, double t1,
                                          std::string* why) {
  const std::vector<ImuSample> slice =
      sliceImuSamples(samples, t0, t1, options_.max_sample_interval);
  if (slice.size() < 2) {
    setWhy(why, "the IMU samples do not cover the interval (or have a gap)");
    return false;
  }
  ImuPreintegration trial(*this);
  for (std::size_t k = 1; k < slice.size(); ++k) {
    if (!trial.integrateSamples(slice[k - 1], slice[k], why)) return false;
  }
  *this = std::move(trial);
  return true;
}

bool ImuPreintegration::repropagate(const Vec3& gyro_bias, const Vec3& accel_bias, std::string* why) {
  if (!gyro_bias.allFinite() || !accel_bias.allFinite()) {
    setWhy(why, "non-finite biases");
    return false;
  }
  if (!options_.keep_measurements && count_ > 0) {
    setWhy(why, "measurements were not kept (keep_measurements = false)");
    return false;
  }
  std::vector<Measurement> kept;
  kept.swap(measurements_);
  reset(gyro_bias, accel_bias);
  for (const Measurement& m : kept) step(m.gyro, m.accel, m.dt);
  measurements_ = std::move(kept);
  return true;
}

PreintegratedDelta ImuPreintegration::correctedDelta(const Vec3& gyro_bias,
                                                     const Vec3& accel_bias) const {
  const Vec3 dbg = gyro_bias - bg_;
  const Vec3 dba = accel_bias - ba_;
  PreintegratedDelta d;
  d.R = orthonormalised(dR_ * expSO3(dRdBg() * dbg));
  d.v = dv_ + dVdBg() * dbg + dVdBa() * dba;
  d.p = dp_ + dPdBg() * dbg + dPdBa() * dba;
  return d;
}

NavState ImuPreintegration::predict(const NavState& state_i) const {
  const PreintegratedDelta d = correctedDelta(state_i.gyro_bias, state_i.accel_bias);
  const Mat3 Ri = state_i.pose.linear();
  const Vec3& g = options_.gravity;
  NavState s = state_i;
  s.t = state_i.t + dt_;
  s.pose.translation() = state_i.pose.translation() + state_i.velocity * dt_ +
                         0.5 * g * dt_ * dt_ + Ri * d.p;
  s.velocity = state_i.velocity + g * dt_ + Ri * d.v;
  s.pose.linear() = orthonormalised(Ri * d.R);
  return s;
}

Vec9 ImuPreintegration::residual(const NavState& state_i, const NavState& state_j) const {
  const PreintegratedDelta d = correctedDelta(state_i.gyro_bias, state_i.accel_bias);
  const Mat3 RiT = state_i.pose.linear().transpose();
  const Vec3& g = options_.gravity;
  Vec9 r;
  r.segment<3>(kErrP) = RiT * (state_j.pose.translation() - state_i.pose.translation() -
                               state_i.velocity * dt_ - 0.5 * g * dt_ * dt_) - d.p;
  r.segment<3>(kErrR) = logSO3(d.R.transpose() * RiT * state_j.pose.linear());
  r.segment<3>(kErrV) = RiT * (state_j.velocity - state_i.velocity - g * dt_) - d.v;
  return r;
}

Vec15 ImuPreintegration::residual15(const NavState& state_i, const NavState& state_j) const {
  Vec15 r;
  r.head<9>() = residual(state_i, state_j);
  r.segment<3>(kErrBg) = state_j.gyro_bias - state_i.gyro_bias;
  r.segment<3>(kErrBa) = state_j.accel_bias - state_i.accel_bias;
  return r;
}

Mat15 ImuPreintegration::stateTransition(const NavState& state_i) const {
  const Vec3 dbg = state_i.gyro_bias - bg_;
  const PreintegratedDelta d = correctedDelta(state_i.gyro_bias, state_i.accel_bias);
  const Mat3 Ri = state_i.pose.linear();
  Mat15 F = Mat15::Identity();
  F.block<3, 3>(kErrP, kErrR) = -Ri * skew(d.p);
  F.block<3, 3>(kErrP, kErrV) = dt_ * Mat3::Identity();
  F.block<3, 3>(kErrP, kErrBg) = Ri * dPdBg();
  F.block<3, 3>(kErrP, kErrBa) = Ri * dPdBa();
  F.block<3, 3>(kErrR, kErrR) = d.R.transpose();
  F.block<3, 3>(kErrR, kErrBg) = rightJacobianSO3(dRdBg() * dbg) * dRdBg();
  F.block<3, 3>(kErrV, kErrR) = -Ri * skew(d.v);
  F.block<3, 3>(kErrV, kErrBg) = Ri * dVdBg();
  F.block<3, 3>(kErrV, kErrBa) = Ri * dVdBa();
  return F;
}

Mat15 ImuPreintegration::processNoise(const NavState& state_i) const {
  Mat15 T = Mat15::Identity();
  const Mat3 Ri = state_i.pose.linear();
  T.block<3, 3>(kErrP, kErrP) = Ri;
  T.block<3, 3>(kErrV, kErrV) = Ri;
  const Mat15 Q = T * cov_ * T.transpose();
  return 0.5 * (Q + Q.transpose());
}

Mat15 ImuPreintegration::propagateCovariance(const NavState& state_i, const Mat15& P_i) const {
  const Mat15 F = stateTransition(state_i);
  const Mat15 P = F * P_i * F.transpose() + processNoise(state_i);
  return 0.5 * (P + P.transpose());
}

}  // namespace core
}  // namespace dynamic_fusion_slam
