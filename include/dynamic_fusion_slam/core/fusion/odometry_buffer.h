/**
 * @file odometry_buffer.h
 * @brief Composes a relative-motion sensor's increments (wheel or external odometry at its own
 * rate) into the motion between two arbitrary stamps, so odometry enters the graph as one
 * relative factor per pair of consecutive keyframes, like the IMU preintegration.
 *
 * Increments T_{b(s)}_{b(e)} with covariance in the body frame at e (types.h) are composed in
 * time order; one that straddles a requested bound is cut by linear interpolation on SE(3)
 * (translation and rotation vector scaled by the covered fraction f, covariance by f). The
 * composed covariance is transported to the end frame with the adjoint:
 *   Z = Z1 Z2:  Sigma = Ad(Z2^-1) Sigma1 Ad(Z2^-1)^T + Sigma2,  Ad(T) = [[R, [t]x R], [0, R]]
 * in the (translation, rotation) order. Increments must cover the interval without gaps
 * longer than max_gap.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <deque>
#include <string>

namespace dynamic_fusion_slam {
namespace core {

/// Adjoint of T for the (translation, rotation) error order.
Mat6 adjointSE3(const Pose3& T);

class OdometryBuffer {
 public:
  /// @p max_gap [s]: largest hole between increments that is still bridged (as no motion
  /// would be wrong: the interval is then refused). @p keep [s]: history kept.
  explicit OdometryBuffer(double max_gap = 0.05, double keep = 5.0)
      : max_gap_(max_gap), keep_(keep) {}

  /// Appends one increment (t_end > t_start, t_start >= the previous t_end - 1e-6).
  /// False (nothing stored) otherwise.
  bool add(const SensorMeasurement& increment);

  /// Latest covered stamp (-inf when empty).
  double coveredUntil() const;
  double coveredFrom() const;

  /**
   * The motion over [t0, t1] (t1 > t0) as a relative measurement (sensor id, kind and the
   * quality figures of the last increment used, dropout counts summed). False when the
   * increments do not cover the interval.
   */
  bool compose(double t0, double t1, SensorMeasurement* out) const;

  /// Drops increments ending before @p t.
  void trimBefore(double t);
  bool empty() const { return increments_.empty(); }

 private:
  double max_gap_;
  double keep_;
  std::deque<SensorMeasurement> increments_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
