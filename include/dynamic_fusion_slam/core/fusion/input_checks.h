/**
 * @file input_checks.h
 * @brief Input hygiene shared by the estimators and the nodelets: finite values, positive
 * definite covariances and strictly increasing stamps per source.
 *
 * A bad input costs that input only: callers drop it, count it and report it; the state is
 * never touched by it.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <map>
#include <string>

namespace dynamic_fusion_slam {
namespace core {

/// Why an input was refused (Ok: accepted).
enum class InputVerdict { Ok, NonFinite, BadCovariance, BadInterval, OutOfOrder, Duplicate, Absurd };

/// Short name of a verdict, used as a diagnostics key suffix.
const char* inputVerdictName(InputVerdict v);

/// Checks an IMU sample: finite, |gyro| <= max_rate [rad/s], |accel| <= max_accel [m/s^2].
InputVerdict checkImuSample(const ImuSample& s, double max_rate = 35.0, double max_accel = 160.0);

/// True when @p cov is finite, symmetric (to 1e-9 relative) and positive definite.
bool isValidCovariance(const Mat6& cov);

/// Checks a measurement's values: finite stamps and pose, t_end >= t_start (relative:
/// t_end > t_start), a rotation part that is orthonormal, a valid covariance.
InputVerdict checkMeasurement(const SensorMeasurement& m);

/**
 * Remembers the last accepted stamp per source and refuses stamps that do not increase
 * (cartographer_ros / robot_localization behaviour: drop, never clear the buffer).
 */
class StampGuard {
 public:
  /// Ok and remembers @p t when t > last(source); Duplicate when equal; OutOfOrder when older.
  InputVerdict accept(const std::string& source, double t);
  /// Last accepted stamp of @p source, or -inf when none.
  double last(const std::string& source) const;
  void reset() { last_.clear(); }

 private:
  std::map<std::string, double> last_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
