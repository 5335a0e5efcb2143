/**
 * @file deskew.h
 * @brief Motion deskew: moves every point of a sweep, measured at its own time, into the LiDAR
 * frame at the END of the sweep (the instant the SensorMeasurement refers to, t_end).
 *
 * The motion over the sweep is a SweepMotion: the pose T_start_tau of the LiDAR at time offset
 * tau in the LiDAR frame at the sweep start. Two sources:
 *  - IMU: the rotation integrated from the gyro samples over the sweep (midpoint rule on
 *    SO(3)), rotated into the LiDAR frame with R_lidar_imu; the translation linear in time;
 *  - constant velocity: the previous relative motion scaled to the sweep length, rotation by
 *    slerp and translation linear in time.
 * p_end = T_start_end^-1 * T_start_tau * p_tau.
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_types.h"
#include "dynamic_fusion_slam/core/types.h"

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// Scales a rigid motion: the motion after a fraction @p s of a constant-twist motion @p T
/// (rotation by the rotation vector, translation linearly). s may exceed 1 (extrapolation).
Pose3 scaleMotion(const Pose3& T, double s);

class SweepMotion;
void deskewToEnd(OrganizedScan* scan, const SweepMotion& motion);

/// The LiDAR's motion over one sweep as a table of poses, cheap to evaluate per point.
class SweepMotion {
 public:
  /// No motion (deskew is a no-op).
  SweepMotion();

  /// Constant velocity: @p T_start_end is the LiDAR pose at the sweep end in the frame at the
  /// start, @p duration [s] the sweep length.
  static SweepMotion constantVelocity(const Pose3& T_start_end, double duration);

  /**
   * Rotation from the gyro of @p imu (times absolute [s], IMU frame) over
   * [t_start, t_start + duration]; samples outside the interval bound it (the rate is held
   * constant beyond the first/last sample). Translation: @p translation_start_end [m] linearly.
   * Returns false (and leaves @p out unchanged) when fewer than 2 finite, time-ordered samples
   * cover any part of the sweep; @p why says what was wrong.
   */
  static bool fromImu(const std::vector<ImuSample>& imu, double t_start, double duration,
                      const Mat3& R_lidar_imu, const Vec3& translation_start_end,
                      SweepMotion* out, std::string* why = nullptr);

  /// Pose of the LiDAR at offset tau [s] in the frame at the sweep END (T_end_tau).
  Pose3 endFromTime(double tau) const;

  /// T_start_end over the whole sweep.
  Pose3 startToEnd() const { return T_start_end_; }
  double duration() const { return duration_; }
  bool isIdentity() const { return identity_; }

 private:
  friend void deskewToEnd(OrganizedScan* scan, const SweepMotion& motion);
  static SweepMotion fromTable(const std::vector<double>& taus, const std::vector<Mat3>& R_start_tau,
                               const Vec3& translation, double duration);
  bool identity_ = true;
  double duration_ = 0.0;
  Pose3 T_start_end_ = Pose3::Identity();
  // Poses T_end_tau sampled at kSamples evenly spaced taus over [0, duration].
  std::vector<Eigen::Matrix3f> R_end_tau_;
  std::vector<Eigen::Vector3f> t_end_tau_;
};

/// Transforms every point of @p scan into the frame at the sweep end (in place; rings keep
/// their order). Ranges and azimuths are left as measured (they drive feature selection).
void deskewToEnd(OrganizedScan* scan, const SweepMotion& motion);

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
