/**
 * @file lidar_odometry.h
 * @brief The ROS-free LiDAR front-end: preprocessing, deskew, features, scan-to-local-map
 * registration, covariance and degeneracy, producing a relative SensorMeasurement per sweep.
 *
 * Frames: "odom" is the local odometry frame of this front-end (identity at the first sweep);
 * the body is the LiDAR frame at the sweep END (t_end = stamp + last point time).
 * measurement.pose = T_{lidar(t_start)}_{lidar(t_end)}, t_start the end of the previous
 * accepted sweep; its covariance (x y z rx ry rz) is in the LiDAR frame at t_end.
 */
#pragma once

#include "dynamic_fusion_slam/core/lidar/deskew.h"
#include "dynamic_fusion_slam/core/lidar/feature_extraction.h"
#include "dynamic_fusion_slam/core/lidar/lidar_types.h"
#include "dynamic_fusion_slam/core/lidar/local_map.h"
#include "dynamic_fusion_slam/core/lidar/preprocessing.h"
#include "dynamic_fusion_slam/core/lidar/registration.h"
#include "dynamic_fusion_slam/core/types.h"

#include <deque>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// Every tunable of the front-end.
struct LidarOdometryOptions {
  std::string sensor_id = "lidar";
  PreprocessOptions preprocess;
  FeatureOptions features;
  LocalMapOptions map;
  RegistrationOptions registration;
  bool deskew = true;                   ///< deskew with IMU rotation or constant velocity
  Mat3 R_lidar_imu = Mat3::Identity();  ///< rotation IMU frame -> LiDAR frame (for the gyro)
  int min_points = 100;                 ///< fewer valid points: sweep dropped
  int min_features = 30;                ///< fewer planar features: sweep dropped
  /// A sweep whose points are identical to the previous sweep's (sweepHash; a frozen driver
  /// republishing its last sweep with a new stamp) is dropped: registered, it would report
  /// "no motion since the last sweep" with the confidence of a good registration.
  bool reject_frozen = true;
  double max_correction_translation = 2.0;  ///< [m] solution this far from the guess: rejected
  double max_correction_rotation_deg = 30.0;  ///< [deg]
  double max_time_gap = 1.0;            ///< [s] longer gap: constant-velocity guess reset to 0
  /// A gap between max_time_gap and this long (the sweeps dropped out) after continuous
  /// sweeps is bridged at the LiDAR-frame velocity of the last step before it, along the path
  /// the gyro turned through; only when the IMU samples cover all of the gap (the last step's
  /// rotation scaled to the gap would scale its noise: 0.6 deg of pitch in 0.1 s became 16 deg
  /// over 3.1 s). Registered from the standstill guess instead, the first sweep after a 3 s
  /// dropout at 1 m/s slid into the old map's nearest minimum (9 cm for 3 m) and the next
  /// ones slipped back 0.2-0.3 m each. The sweep is registered from the standstill guess as
  /// well (the robot may have stopped; a guess metres off slides into a wrong minimum rather
  /// than failing) and the plausible result with the larger inlier share is kept. 0: never.
  double max_bridged_gap = 5.0;
  /// After a gap (longer than max_time_gap, bridged or not) a registration that fails or keeps
  /// less than this share of the inlier share before the gap is lost, not a measurement: the
  /// local map restarts from the sweep at its guessed pose and the next sweep is measured
  /// against it (map_initialised, like the first sweep). After outdoor_park's 6 s of fog the
  /// first sweep kept 2-9% inliers against 57% before, and its confident wrong step, and the
  /// next ones against the mixed map (16-18%), misled the fusion (the recording's ATE 0.032 ->
  /// 0.096 m once the rotation guess came from the gyro). 0: never.
  double gap_min_inlier_fraction = 0.5;
  /// With a motion guess (prediction or constant velocity) register at the final gates from
  /// the first iteration (no coarse stage); the coarse-to-fine schedule runs again when that
  /// fails, moves implausibly far, or keeps fewer inliers than fine_start_min_inlier_fraction
  /// of the previous sweep's share (a guess off by more than the final gates loses inliers
  /// instead of failing); the result with the larger inlier share is kept.
  bool fine_start_with_guess = true;
  double fine_start_min_inlier_fraction = 0.8;  ///< [0, 1]
  /// Covariance of the constant-velocity deskew error: without a prediction the translation
  /// over a sweep is the previous one, so a measurement misses about this share of the change
  /// of motion a dt^2 (measured 0.7-0.9 on the simulator), with a the accelerometer's deviation
  /// from its running mean around t_start (LiDAR frame). Adds (gain dt^2)^2 a a^T to the
  /// translation covariance when IMU samples are given and no prediction; 0: off.
  double deskew_accel_gain = 0.9;
  double accel_mean_time = 2.0;         ///< [s] time constant of the accelerometer's running mean
  /// IMU-propagated translation guess (no prediction given, IMU samples given, a velocity
  /// known): the constant-velocity translation plus the velocity change the accelerometer
  /// measured, (dt_prev + dt) / 2 * dt * (a - running mean), a the mean specific force
  /// around t_start (LiDAR frame; the running mean stands in for gravity and bias). The
  /// rotation guess is the gyro's either way. Off by default: the translation then follows
  /// the previous sweep (constant velocity).
  bool imu_velocity_guess = false;
  bool want_registered_scan = false;    ///< build LidarResult::registered_scan (costs a voxel pass)
  double scan_voxel = 0.2;              ///< [m] voxel of the registered scan
  std::string validate() const;         ///< empty when valid, otherwise every problem
};

/// Timings of one process() call [ms].
struct LidarTiming {
  double preprocess_ms = 0, deskew_ms = 0, features_ms = 0, registration_ms = 0, map_ms = 0,
         total_ms = 0;
};

/// The outcome of one sweep.
struct LidarResult {
  bool valid = false;            ///< measurement usable
  std::string reason;            ///< why not valid ("" when valid)
  std::string note;              ///< fallbacks used (rings/times recovered, IMU refused, ...)
  bool map_initialised = false;  ///< this (first) sweep created the local map; no measurement
  bool map_restarted = false;    ///< ... again: lost after a gap (gap_min_inlier_fraction)
  bool keyframe_added = false;
  SensorMeasurement measurement; ///< kind Lidar, relative; valid mirrors `valid`
  Pose3 pose_odom = Pose3::Identity();  ///< T_odom_lidar at t_end (last good pose if invalid)
  Cloud::Ptr registered_scan;    ///< deskewed, voxelised scan in odom (want_registered_scan)
  PreprocessStats preprocess;
  FeatureStats features;
  RegistrationResult registration;
  LidarTiming timing;
};

/// How much IMU a caller of LidarOdometry with options @p o should buffer [s]:
/// max_bridged_gap + max_time_gap (a bridged gap needs the gyro over all of it), at least 1 s.
double lidarImuBufferSeconds(const LidarOdometryOptions& o);

/// The samples of @p buffer (time-ordered) from stamp @p from on: what a caller of
/// LidarOdometry::process() passes, with @p from = its imuNeededFrom().
std::vector<ImuSample> imuSamplesFrom(const std::deque<ImuSample>& buffer, double from);

/// Appends @p s to @p buffer when it is newer than the last sample (false, and nothing
/// changes, otherwise), then drops the samples older than @p keep_seconds before it (two at
/// least stay): the IMU buffer callers of LidarOdometry keep (lidarImuBufferSeconds()).
bool appendImuSample(std::deque<ImuSample>* buffer, const ImuSample& s, double keep_seconds);

/// LiDAR odometry against a sliding-window local map. Not thread-safe; one instance per sensor.
class LidarOdometry {
 public:
  explicit LidarOdometry(const LidarOdometryOptions& opt = LidarOdometryOptions());

  /// Replaces the options; returns validate()'s message and keeps the old ones when invalid.
  std::string setOptions(const LidarOdometryOptions& opt);
  const LidarOdometryOptions& options() const { return opt_; }

  /**
   * Processes one sweep. @p imu (optional): samples around [stamp, t_end] in the IMU frame
   * (absolute stamps [s]) for deskew and the rotation guess. @p prediction (optional): the
   * predicted T_{lidar(lastSweepEnd())}_{lidar(t_end)}; otherwise constant velocity.
   * Bad input returns valid=false with a reason; the state and the map stay untouched.
   */
  LidarResult process(const LidarSweep& sweep, const std::vector<ImuSample>* imu = nullptr,
                      const Pose3* prediction = nullptr);

  /// Forgets the map, the pose and the velocity.
  void reset();

  const LocalMap& localMap() const { return map_; }
  Pose3 pose() const { return pose_; }               ///< T_odom_lidar at lastSweepEnd()
  double lastSweepEnd() const { return last_t_end_; } ///< [s]
  bool initialised() const { return initialised_; }

  /// The oldest IMU stamp the next sweep can use [s] (max_time_gap before lastSweepEnd(); -inf
  /// before the first sweep): callers pass the samples from it on, not their whole buffer.
  double imuNeededFrom() const;
  /// How much IMU a caller should buffer [s]: lidarImuBufferSeconds(options()).
  double imuBufferSeconds() const;

 private:
  LidarResult invalid(LidarResult r, const std::string& why);
  /// A (new) local map starts at this sweep (stamp, t_end) at pose_: the stamps, no velocity,
  /// and @p r marked map_initialised with @p reason (no measurement).
  void mapStarted(LidarResult* r, double stamp, double t_end, const std::string& reason);
  /// Deskews @p scan to its end: rotation from @p imu when it covers the sweep (else from
  /// @p motion), translation from @p motion (T_start_end over the sweep; nullptr: none, and
  /// without IMU no deskew). Returns whether it deskewed; @p imu_why: why the IMU was refused.
  bool deskewSweep(OrganizedScan* scan, const std::vector<ImuSample>* imu, const Pose3* motion,
                   std::string* imu_why) const;
  LidarOdometryOptions opt_;
  std::string options_error_;
  LocalMap map_;
  bool initialised_ = false;
  double last_stamp_ = 0.0;
  double last_t_end_ = 0.0;
  Pose3 pose_ = Pose3::Identity();
  bool have_velocity_ = false;
  Pose3 last_rel_ = Pose3::Identity();
  double last_dt_ = 0.0;
  double last_inlier_ratio_ = -1.0;     ///< of the previous registered sweep (-1: none)
  int dropouts_ = 0;
  bool have_hash_ = false;
  std::uint64_t last_hash_ = 0;         ///< sweepHash of the last sweep that was not frozen
  bool have_accel_mean_ = false;
  Vec3 accel_mean_ = Vec3::Zero();      ///< running mean of the specific force, LiDAR frame [m/s^2]
  // The first sweep is mapped before its translation is known; it is kept raw (with the IMU
  // samples that deskewed its rotation) to be deskewed again and the map rebuilt once the
  // first registration gives a velocity.
  bool map_needs_redeskew_ = false;
  OrganizedScan init_scan_;
  std::vector<ImuSample> init_imu_;
};

/**
 * Scan-to-scan registration of two sweeps with the same machinery (rings recovered, features,
 * no deskew): the target's dense feature sets become a FeatureMap, the source's selected
 * features are registered to it. Returns T_target_source.
 */
RegistrationResult registerSweeps(const LidarSweep& source, const LidarSweep& target,
                                  const Pose3& initial, const LidarOdometryOptions& opt);

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
