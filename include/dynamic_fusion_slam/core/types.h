/**
 * @file types.h
 * @brief ROS-free value types shared by every part of the core.
 *
 * Units follow REP-103 (metres, radians, seconds, m/s^2, rad/s). Times are
 * seconds as double (the ROS stamp converted once at the boundary). Poses
 * are rigid transforms T_a_b mapping points from frame b into frame a.
 * Covariances of poses are 6x6 in the ROS order (x, y, z, rot_x, rot_y,
 * rot_z), the rotational part as a right-perturbation in the tangent space.
 */
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Pose3 = Eigen::Isometry3d;

/// Kinds of sensor the fusion knows about.
enum class SensorKind : std::uint8_t { Imu = 0, Lidar = 1, Stereo = 2, Rgbd = 3, Odometry = 4 };

/// Human-readable name of a SensorKind ("imu", "lidar", ...).
const char* sensorKindName(SensorKind kind);

/// One IMU sample in the IMU's own frame (REP-145: specific force, not gravity-compensated).
struct ImuSample {
  double t = 0.0;                      ///< stamp [s]
  Vec3 gyro = Vec3::Zero();            ///< angular rate [rad/s]
  Vec3 accel = Vec3::Zero();           ///< specific force [m/s^2]; at rest ~ +9.81 on the up axis
};

/// A stamped pose.
struct StampedPose {
  double t = 0.0;
  Pose3 pose = Pose3::Identity();
};

/// A trajectory: stamped poses in increasing time order.
using Trajectory = std::vector<StampedPose>;

/// The reliability figures a front-end attaches to each measurement; unused fields stay at
/// their "not available" value (negative or NaN as documented per field).
struct QualityFigures {
  int feature_count = -1;               ///< features / points used (-1: n/a)
  int tracked_count = -1;               ///< features tracked from the previous frame (-1: n/a)
  double inlier_ratio = -1.0;           ///< share of inliers in [0,1] (-1: n/a)
  double residual_rms = -1.0;           ///< RMS residual after registration [m or px] (-1: n/a)
  std::array<double, 6> hessian_eigenvalues{{0, 0, 0, 0, 0, 0}};  ///< ascending; all 0: n/a
  double degeneracy = 0.0;              ///< 0 well constrained .. 1 fully degenerate
  Vec3 degenerate_direction = Vec3::Zero();  ///< unit translation direction least constrained (0 if none)
  double entropy = -1.0;                ///< image entropy [bits] or scan range entropy (-1: n/a)
  double illumination_mean = -1.0;      ///< mean intensity in [0,255] (-1: n/a)
  double illumination_change = 0.0;     ///< change of mean intensity to the previous frame
  double blur = -1.0;                   ///< sharpness measure (variance of Laplacian); low = blurred
  double coverage = -1.0;               ///< share of image cells with a feature, [0,1]
  bool frozen = false;                  ///< input identical to the previous one
  int dropout_count = 0;                ///< inputs missed/dropped since the previous measurement
  double saturated_share = -1.0;        ///< share of saturated pixels in [0,1] (glare; -1: n/a)
};

/**
 * A front-end's measurement for the fusion.
 * Relative: pose = T_{body(t_start)}_{body(t_end)}, i.e. the body motion over [t_start, t_end]
 * expressed in the body frame at t_start. Absolute: pose = T_map_body(t_end).
 */
struct SensorMeasurement {
  std::string sensor_id;                ///< unique per sensor instance (e.g. "lidar", "stereo")
  SensorKind kind = SensorKind::Odometry;
  double t_start = 0.0;                 ///< [s]
  double t_end = 0.0;                   ///< [s]
  bool absolute = false;
  bool valid = true;                    ///< false: the front-end failed (pose meaningless)
  Pose3 pose = Pose3::Identity();
  Mat6 covariance = Mat6::Identity();   ///< (x y z rx ry rz), in the body frame at t_end
  QualityFigures quality;
};

/// Estimated navigation state.
struct NavState {
  double t = 0.0;
  Pose3 pose = Pose3::Identity();       ///< T_world_body
  Vec3 velocity = Vec3::Zero();         ///< in world [m/s]
  Vec3 gyro_bias = Vec3::Zero();
  Vec3 accel_bias = Vec3::Zero();
};

/// Standard gravity [m/s^2]; world z is up (REP-103), so gravity is (0, 0, -kGravity).
constexpr double kGravity = 9.80665;

}  // namespace core
}  // namespace dynamic_fusion_slam
