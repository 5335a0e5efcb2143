/**
 * @file imu_preintegration.h
 * @brief On-manifold IMU preintegration between two keyframes (Forster et al., "On-Manifold
 * Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017), with the noise
 * covariance, the bias Jacobians, first-order bias correction, prediction and the residual of
 * a preintegration factor.
 *
 * Frames and conventions:
 * - World frame z up (REP-103), gravity @c options.gravity (default (0, 0, -kGravity)).
 * - Samples are in the IMU frame, taken as the body frame (the caller applies the extrinsic).
 * - Error state of a NavState, 15 entries in this order (the first 6 are the pose order of
 *   types.h): position [m, world, additive], rotation [rad, right perturbation
 *   R = R_hat Exp(dphi)], velocity [m/s, world, additive], gyro bias [rad/s], accel bias
 *   [m/s^2] (kErrP, kErrR, kErrV, kErrBg, kErrBa below).
 * - The preintegrated deltas (dR, dv, dp) are expressed in the body frame at the start of the
 *   interval (time i) and are independent of the state at i, gravity and the initial velocity.
 *   Their error vector uses the same order: (delta p, delta phi, delta v) for the 9x9 block,
 *   followed by (gyro bias, accel bias) drift for the 15x15 covariance.
 *
 * Integration per sample interval k (bias-corrected rate w and specific force a held over dt,
 * or the mean of the two samples bounding the interval):
 *   dR_{k+1} = dR_k Exp(w dt)
 *   dv_{k+1} = dv_k + dR_mid a dt,          dR_mid = dR_k Exp(w dt / 2)
 *   dp_{k+1} = dp_k + dv_k dt + 1/2 dR_mid a dt^2
 * The noise covariance and the bias Jacobians are propagated with the exact linearisation of
 * these discrete equations; the measurement noise is the discrete white noise of the given
 * densities (variance sigma^2 / dt), the bias random walk adds sigma_b^2 dt per interval.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Vec15 = Eigen::Matrix<double, 15, 1>;
using Mat15 = Eigen::Matrix<double, 15, 15>;

/// Offsets of the blocks of the 15-dim error state (and of the preintegration residual).
constexpr int kErrP = 0;
constexpr int kErrR = 3;
constexpr int kErrV = 6;
constexpr int kErrBg = 9;
constexpr int kErrBa = 12;

/// Right Jacobian of SO(3): Exp(w + d) ~= Exp(w) Exp(Jr(w) d).
Mat3 rightJacobianSO3(const Vec3& w);
/// Inverse of the right Jacobian: Log(Exp(w) Exp(d)) ~= w + Jr^-1(w) d.
Mat3 rightJacobianInverseSO3(const Vec3& w);

/// Noise model and input limits of the preintegration. Defaults: the ADIS16448 of EuRoC.
struct PreintegrationOptions {
  double gyro_noise_density = 1.6968e-4;   ///< [rad/s/sqrt(Hz)]
  double accel_noise_density = 2.0e-3;     ///< [m/s^2/sqrt(Hz)]
  double gyro_random_walk = 1.9393e-5;     ///< gyro bias random walk [rad/s^2/sqrt(Hz)]
  double accel_random_walk = 3.0e-3;       ///< accel bias random walk [m/s^3/sqrt(Hz)]
  Vec3 gravity = Vec3(0.0, 0.0, -kGravity);  ///< in world [m/s^2]
  /// Longest sample interval integrated [s]; a longer one is a gap and refused.
  double max_sample_interval = 0.05;
  double max_rate = 35.0;                  ///< |gyro| above this is refused [rad/s]
  double max_accel = 160.0;                ///< |accel| above this is refused [m/s^2]
  /// Keep the integrated measurements so that repropagate() can re-integrate them.
  bool keep_measurements = true;
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Bias-corrected preintegrated deltas (body frame at i).
struct PreintegratedDelta {
  Mat3 R = Mat3::Identity();
  Vec3 v = Vec3::Zero();
  Vec3 p = Vec3::Zero();
};

/**
 * Samples of @p samples (increasing stamps) covering [t0, t1], with the first and last
 * linearly interpolated at t0 and t1. Empty when the samples do not cover the interval or
 * t1 <= t0. Non-finite samples are passed through (the integrator refuses them).
 * @p max_interval > 0: also empty when two consecutive samples used (the two bracketing t0 and
 * the two bracketing t1 included) are more than max_interval apart. An end interpolated
 * inside a dropout would otherwise stand for the whole of it: two noisy samples 0.5 s apart
 * made a 0.05 s piece of the gap look like 2 m/s^2 of missing gravity.
 */
std::vector<ImuSample> sliceImuSamples(const std::vector<ImuSample>& samples, double t0, double t1,
                                       double max_interval = 0.0);

/**
 * Preintegrated IMU measurement between keyframes i and j. Integrate the samples of (t_i, t_j]
 * with integrate()/integrateSamples()/integrateInterval(); a refused input leaves the object
 * unchanged and reports why. Not thread-safe; cheap to copy.
 */
class ImuPreintegration {
 public:
  /// @p gyro_bias, @p accel_bias: the biases the deltas are linearised at (usually state i's).
  explicit ImuPreintegration(const PreintegrationOptions& options = PreintegrationOptions(),
                             const Vec3& gyro_bias = Vec3::Zero(),
                             const Vec3& accel_bias = Vec3::Zero());

  /// Clears the deltas and sets new linearisation biases.
  void reset(const Vec3& gyro_bias, const Vec3& accel_bias);

  /**
   * Integrates a raw measurement (rate [rad/s], specific force [m/s^2], IMU frame) held for
   * @p dt [s]. Refuses (false, reason in @p why) dt <= 0, dt > max_sample_interval,
   * non-finite or implausible values.
   */
  bool integrate(const Vec3& gyro, const Vec3& accel, double dt, std::string* why = nullptr);

  /// Integrates the interval between two consecutive samples with their mean measurement.
  bool integrateSamples(const ImuSample& a, const ImuSample& b, std::string* why = nullptr);

  /**
   * Integrates the samples covering [t0, t1] (interpolated at both ends, see
   * sliceImuSamples). All or nothing: on any refusal the object is unchanged.
   */
  bool integrateInterval(const std::vector<ImuSample>& samples, double t0, double t1,
                         std::string* why = nullptr);

  /// Re-integrates the kept measurements at new linearisation biases (keep_measurements).
  bool repropagate(const Vec3& gyro_bias, const Vec3& accel_bias, std::string* why = nullptr);

  double deltaTime() const { return dt_; }            ///< integrated time [s]
  int sampleCount() const { return count_; }          ///< integrated intervals
  const Mat3& deltaR() const { return dR_; }
  const Vec3& deltaV() const { return dv_; }          ///< [m/s]
  const Vec3& deltaP() const { return dp_; }          ///< [m]
  const Vec3& gyroBias() const { return bg_; }        ///< linearisation gyro bias
  const Vec3& accelBias() const { return ba_; }       ///< linearisation accel bias
  const PreintegrationOptions& options() const { return options_; }

  /// 15x15 covariance of (dp, dphi, dv, bias drifts) including the bias random walk.
  const Mat15& covariance15() const { return cov_; }
  /// 9x9 covariance of (dp, dphi, dv).
  Mat9 covariance9() const { return cov_.topLeftCorner<9, 9>(); }

  // Bias Jacobians of the deltas at the linearisation biases.
  Mat3 dRdBg() const { return jac_.block<3, 3>(kErrR, 0); }  ///< of Log(dR)
  Mat3 dVdBg() const { return jac_.block<3, 3>(kErrV, 0); }
  Mat3 dVdBa() const { return jac_.block<3, 3>(kErrV, 3); }
  Mat3 dPdBg() const { return jac_.block<3, 3>(kErrP, 0); }
  Mat3 dPdBa() const { return jac_.block<3, 3>(kErrP, 3); }

  /// First-order bias correction of the deltas to biases (@p gyro_bias, @p accel_bias).
  PreintegratedDelta correctedDelta(const Vec3& gyro_bias, const Vec3& accel_bias) const;

  /// State at t_i + deltaTime() predicted from @p state_i (deltas corrected to its biases;
  /// biases held).
  NavState predict(const NavState& state_i) const;

  /**
   * Residual of the preintegration factor, (r_p, r_phi, r_v), body frame at i, deltas corrected
   * to state_i's biases:
   *   r_p   = R_i^T (p_j - p_i - v_i dt - 1/2 g dt^2) - dp(b_i)
   *   r_phi = Log(dR(b_i)^T R_i^T R_j)
   *   r_v   = R_i^T (v_j - v_i - g dt) - dv(b_i)
   * Zero for state_j = predict(state_i); whiten with covariance9().
   */
  Vec9 residual(const NavState& state_i, const NavState& state_j) const;

  /// residual() followed by the bias drifts (bg_j - bg_i, ba_j - ba_i); whiten with
  /// covariance15().
  Vec15 residual15(const NavState& state_i, const NavState& state_j) const;

  /// Jacobian of predict() w.r.t. the 15-dim error state at i (kErr* order): x_j error =
  /// F x_i error.
  Mat15 stateTransition(const NavState& state_i) const;

  /// The preintegration noise mapped into the 15-dim error state at j (R_i rotates dp, dv).
  Mat15 processNoise(const NavState& state_i) const;

  /// Linearised covariance propagation: F P F^T + processNoise(state_i).
  Mat15 propagateCovariance(const NavState& state_i, const Mat15& P_i) const;

 private:
  struct Measurement {
    Vec3 gyro;
    Vec3 accel;
    double dt;
  };
  bool check(const Vec3& gyro, const Vec3& accel, double dt, std::string* why) const;
  void step(const Vec3& gyro, const Vec3& accel, double dt);

  PreintegrationOptions options_;
  Vec3 bg_ = Vec3::Zero();
  Vec3 ba_ = Vec3::Zero();
  double dt_ = 0.0;
  int count_ = 0;
  Mat3 dR_ = Mat3::Identity();
  Vec3 dv_ = Vec3::Zero();
  Vec3 dp_ = Vec3::Zero();
  Mat15 cov_ = Mat15::Zero();
  /// d(dp, dphi, dv) / d(bg, ba): 9x6.
  Eigen::Matrix<double, 9, 6> jac_ = Eigen::Matrix<double, 9, 6>::Zero();
  std::vector<Measurement> measurements_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
