/**
 * @file strapdown.h
 * @brief Strapdown inertial propagation of a NavState between IMU samples.
 *
 * World frame z up (REP-103), gravity (0, 0, -kGravity). Samples are in the IMU frame, which is
 * taken as the body frame here (the caller applies the extrinsic). Midpoint integration of the
 * rotation on SO(3) and trapezoidal integration of the specific force.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// Rotation matrix exp(w^) for a rotation vector w [rad] (Rodrigues, stable near 0).
Mat3 expSO3(const Vec3& w);

/// Rotation vector of R (inverse of expSO3), |result| <= pi.
Vec3 logSO3(const Mat3& R);

/// Skew-symmetric matrix of v.
Mat3 skew(const Vec3& v);

/**
 * Propagates @p state from sample @p a to sample @p b (b.t > a.t) with the state's biases.
 * Returns false and leaves the state untouched when dt <= 0 or a value is not finite.
 */
bool strapdownStep(NavState& state, const ImuSample& a, const ImuSample& b);

/**
 * Estimates the initial attitude (roll, pitch; yaw = 0) and the gyro bias (the mean rate)
 * from samples taken at rest. Returns false when there are too few samples or the robot is
 * clearly moving: mean specific force far from g, samples scattering more than noise
 * (gyro standard deviation above @p max_rate [rad/s], accelerometer above 0.5 m/s^2), or a
 * mean rate above 0.2 rad/s (larger than any plausible bias).
 */
bool initialiseAtRest(const std::vector<ImuSample>& samples, NavState& state,
                      double max_rate = 0.05, std::string* why = nullptr);

}  // namespace core
}  // namespace dynamic_fusion_slam
