/**
 * @file scenario.h
 * @brief The options tree of one simulated scenario, loaded from YAML and validated in one place.
 *
 * Units: seconds, metres, radians (except keys ending in _deg), Hz. See the YAML files in scenarios/ for
 * the file format; every key is optional and falls back to the defaults below.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <cstdint>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

enum class WorldType { IndoorHall, OutdoorPark, Corridor };
enum class TrajectoryProfile { Ground, Handheld };
enum class TrajectoryShape { Loop, Line };
enum class CameraMode { Stereo, Rgbd };

/// Kinds of injected fault. `magnitude` of a FaultSpec means, per kind:
/// Dropout: unused; Fog: visibility range [m]; Darkness: brightness factor in (0,1);
/// Glare: strength in (0,1]; Blur: Gaussian sigma [px]; Occlusion: covered image fraction
/// in (0,1); Frozen: unused; NoiseBurst: noise multiplier (>1); BiasJump: accel bias step
/// [m/s^2] (gyro gets magnitude*0.02 rad/s); TimeOffset: stamp shift [s]; Crowd: number of
/// extra walking people.
enum class FaultKind {
  Dropout, Fog, Darkness, Glare, Blur, Occlusion, Frozen, NoiseBurst, BiasJump, TimeOffset, Crowd
};

/// Parse "dropout", "fog", ...; throws std::runtime_error on an unknown name.
FaultKind faultKindFromString(const std::string& name);
const char* faultKindName(FaultKind kind);
const char* worldTypeName(WorldType type);

/// One scheduled fault: active for t in [start, end).
struct FaultSpec {
  FaultKind kind = FaultKind::Dropout;
  std::string sensor = "camera";  ///< "imu", "lidar", "camera" or "wheel" ("world" for crowd)
  double start = 0.0;             ///< [s]
  double end = 0.0;               ///< [s]
  double magnitude = 0.0;         ///< meaning per kind, see FaultKind
};

struct WorldOptions {
  WorldType type = WorldType::IndoorHall;
  int moving_objects = 2;         ///< always-present moving boxes / people
  double moving_speed = 0.8;      ///< [m/s] typical speed of moving objects
  double clearance = 1.0;         ///< min distance of static obstacles to the path [m]
  std::string validate() const;
};

struct TrajectoryOptions {
  TrajectoryProfile profile = TrajectoryProfile::Ground;
  TrajectoryShape shape = TrajectoryShape::Loop;
  double speed = 1.0;             ///< mean horizontal speed [m/s]
  double radius_x = 10.0;         ///< loop semi-axis along world x [m]
  double radius_y = 6.0;          ///< loop semi-axis along world y [m]
  double center_x = 0.0;          ///< loop centre / line start y offset [m]
  double center_y = 0.0;
  double start_x = 0.0;           ///< line start x [m] (shape: line)
  double height = 0.3;            ///< base height above the ground [m]
  double wobble = 1.0;            ///< scale of the path / attitude perturbations (0: none)
  double attitude_amplitude = 0.15;  ///< handheld roll/pitch amplitude [rad]
  std::string validate() const;
};

struct ImuOptions {
  bool enabled = true;
  double rate = 200.0;                  ///< [Hz]
  double gyro_noise_density = 0.005;    ///< [rad/s/sqrt(Hz)]
  double accel_noise_density = 0.05;    ///< [m/s^2/sqrt(Hz)]
  double gyro_bias_walk = 1e-5;         ///< [rad/s^2/sqrt(Hz)]
  double accel_bias_walk = 1e-3;        ///< [m/s^3/sqrt(Hz)]
  Vec3 initial_gyro_bias = Vec3::Zero();   ///< [rad/s]
  Vec3 initial_accel_bias = Vec3::Zero();  ///< [m/s^2]
  std::string validate() const;
};

struct LidarOptions {
  bool enabled = true;
  double rate = 10.0;                 ///< sweeps per second [Hz]
  int rings = 16;
  int columns = 1800;                 ///< firings per sweep
  double min_elevation_deg = -15.0;
  double max_elevation_deg = 15.0;
  double min_range = 0.5;             ///< [m]
  double max_range = 100.0;           ///< [m]
  double range_noise = 0.02;          ///< sigma [m]
  double intensity_noise = 2.0;       ///< sigma [intensity units]
  double ring_firing_interval = 2.304e-6;  ///< time between rings of one column [s]
  bool motion_distortion = true;      ///< cast each column from its own pose
  std::string validate() const;
};

struct CameraOptions {
  bool enabled = true;
  CameraMode mode = CameraMode::Stereo;
  double rate = 20.0;        ///< [Hz]
  int width = 640;
  int height = 480;
  double fx = 400.0, fy = 400.0;   ///< [px]; cx, cy < 0: image centre
  double cx = -1.0, cy = -1.0;
  double baseline = 0.12;    ///< [m] (stereo)
  double pixel_noise = 2.0;  ///< sigma [grey levels]
  double exposure = 1.0;     ///< brightness gain
  double depth_min = 0.3;    ///< RGB-D valid depth [m]
  double depth_max = 10.0;
  double depth_noise = 0.0015;  ///< RGB-D depth sigma = depth_noise * Z^2 [m]
  int threads = 2;           ///< rendering threads
  std::string validate() const;
};

struct WheelOptions {
  bool enabled = true;
  double rate = 50.0;           ///< [Hz]
  double linear_noise = 0.02;   ///< sigma of forward speed [m/s]
  double angular_noise = 0.01;  ///< sigma of yaw rate [rad/s]
  double slip = 0.02;           ///< sigma of the (slowly varying) scale error of the speed
  std::string validate() const;
};

struct ExtrinsicsOptions {
  Pose3 T_base_imu = Pose3::Identity();
  Pose3 T_base_lidar = Pose3::Identity();
  Pose3 T_base_camera = Pose3::Identity();  ///< left camera optical frame
};

/// Everything a scenario defines.
struct ScenarioOptions {
  std::string name = "unnamed";
  std::uint64_t seed = 1;
  double duration = 60.0;          ///< [s]
  double ground_truth_rate = 100.0;  ///< [Hz]
  WorldOptions world;
  TrajectoryOptions trajectory;
  ImuOptions imu;
  LidarOptions lidar;
  CameraOptions camera;
  WheelOptions wheel;
  ExtrinsicsOptions extrinsics;
  std::vector<FaultSpec> faults;

  /// Empty if valid, else one line per problem.
  std::string validate() const;
};

/// Default extrinsics used when a scenario gives none: IMU 5 cm behind the base origin,
/// LiDAR 0.4 m above it, camera 0.2 m ahead looking forward (optical frame).
ExtrinsicsOptions defaultExtrinsics();

/// Load a scenario YAML file; throws std::runtime_error naming the file and the bad key.
ScenarioOptions loadScenario(const std::string& path);
/// Same from YAML text (for tests).
ScenarioOptions parseScenario(const std::string& yaml_text);

/// Pose from translation [m] and roll-pitch-yaw [rad] (R = Rz(yaw) Ry(pitch) Rx(roll)).
Pose3 poseFromXyzRpy(const Vec3& xyz, const Vec3& rpy);

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
