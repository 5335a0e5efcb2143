#include "dynamic_fusion_slam/core/sim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }

void check(std::ostringstream& os, bool ok, const std::string& what) {
  if (!ok) os << what << "\n";
}

/// Reads the keys of one YAML map, remembering which were used so unknown keys can be reported.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string where) : node_(node), where_(std::move(where)) {
    if (present(node_) && !node_.IsMap()) throw std::runtime_error(where_ + ": expected a map");
  }
  static bool present(const YAML::Node& n) { return n.IsDefined() && !n.IsNull(); }
  /// The value of key, or an undefined node (const access never inserts).
  YAML::Node lookup(const std::string& key) const {
    if (!present(node_)) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& cn = node_;
    return cn[key];
  }
  template <typename T>
  void get(const std::string& key, T& value) {
    used_.insert(key);
    const YAML::Node n = lookup(key);
    if (!present(n)) return;
    try {
      value = n.as<T>();
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(where_ + "." + key + ": cannot parse value (" + e.what() + ")");
    }
  }
  void getVec3(const std::string& key, Vec3& value) {
    used_.insert(key);
    const YAML::Node n = lookup(key);
    if (!present(n)) return;
    if (!n.IsSequence() || n.size() != 3)
      throw std::runtime_error(where_ + "." + key + ": expected a list of 3 numbers");
    try {
      value = Vec3(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(where_ + "." + key + ": cannot parse value (" + e.what() + ")");
    }
  }
  YAML::Node child(const std::string& key) {
    used_.insert(key);
    return lookup(key);
  }
  void finish() const {
    if (!present(node_)) return;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      if (used_.count(key) == 0) throw std::runtime_error(where_ + ": unknown key '" + key + "'");
    }
  }

 private:
  YAML::Node node_;
  std::string where_;
  std::set<std::string> used_;
};

Pose3 readPose(const YAML::Node& node, const std::string& where, const Pose3& fallback) {
  if (!MapReader::present(node)) return fallback;
  MapReader r(node, where);
  Vec3 xyz = fallback.translation();
  Vec3 rpy = Vec3::Constant(std::nan(""));
  Vec3 rpy_deg = Vec3::Constant(std::nan(""));
  r.getVec3("xyz", xyz);
  r.getVec3("rpy", rpy);
  r.getVec3("rpy_deg", rpy_deg);
  r.finish();
  Pose3 out = fallback;
  out.translation() = xyz;
  if (std::isfinite(rpy.x())) out = poseFromXyzRpy(xyz, rpy);
  if (std::isfinite(rpy_deg.x())) out = poseFromXyzRpy(xyz, rpy_deg * kDegToRad);
  if (!out.matrix().allFinite()) throw std::runtime_error(where + ": non-finite pose");
  return out;
}

WorldType worldTypeFromString(const std::string& s) {
  if (s == "indoor_hall") return WorldType::IndoorHall;
  if (s == "outdoor_park") return WorldType::OutdoorPark;
  if (s == "corridor") return WorldType::Corridor;
  throw std::runtime_error("world.type: unknown world '" + s +
                           "' (expected indoor_hall, outdoor_park or corridor)");
}

std::string normaliseSensor(const std::string& s) {
  if (s == "stereo" || s == "rgbd" || s == "camera") return "camera";
  if (s == "imu" || s == "lidar" || s == "wheel" || s == "world") return s;
  if (s == "odom" || s == "wheel_odom") return "wheel";
  throw std::runtime_error("faults: unknown sensor '" + s +
                           "' (expected imu, lidar, camera, wheel or world)");
}

ScenarioOptions parseRoot(const YAML::Node& root) {
  if (!root || !root.IsMap()) throw std::runtime_error("scenario: top level must be a map");
  ScenarioOptions o;
  o.extrinsics = defaultExtrinsics();
  MapReader r(root, "scenario");
  r.get("name", o.name);
  r.get("seed", o.seed);
  r.get("duration", o.duration);
  r.get("ground_truth_rate", o.ground_truth_rate);

  {
    MapReader w(r.child("world"), "world");
    std::string type = worldTypeName(o.world.type);
    w.get("type", type);
    o.world.type = worldTypeFromString(type);
    w.get("moving_objects", o.world.moving_objects);
    w.get("moving_speed", o.world.moving_speed);
    w.get("clearance", o.world.clearance);
    w.finish();
  }
  {
    MapReader t(r.child("trajectory"), "trajectory");
    std::string profile = "ground", shape = "loop";
    t.get("profile", profile);
    t.get("shape", shape);
    if (profile == "ground") o.trajectory.profile = TrajectoryProfile::Ground;
    else if (profile == "handheld") o.trajectory.profile = TrajectoryProfile::Handheld;
    else throw std::runtime_error("trajectory.profile: '" + profile + "' (expected ground or handheld)");
    if (shape == "loop") o.trajectory.shape = TrajectoryShape::Loop;
    else if (shape == "line") o.trajectory.shape = TrajectoryShape::Line;
    else throw std::runtime_error("trajectory.shape: '" + shape + "' (expected loop or line)");
    t.get("speed", o.trajectory.speed);
    t.get("radius_x", o.trajectory.radius_x);
    t.get("radius_y", o.trajectory.radius_y);
    t.get("center_x", o.trajectory.center_x);
    t.get("center_y", o.trajectory.center_y);
    t.get("start_x", o.trajectory.start_x);
    t.get("height", o.trajectory.height);
    t.get("wobble", o.trajectory.wobble);
    t.get("attitude_amplitude", o.trajectory.attitude_amplitude);
    t.finish();
  }
  {
    MapReader i(r.child("imu"), "imu");
    i.get("enabled", o.imu.enabled);
    i.get("rate", o.imu.rate);
    i.get("gyro_noise_density", o.imu.gyro_noise_density);
    i.get("accel_noise_density", o.imu.accel_noise_density);
    i.get("gyro_bias_walk", o.imu.gyro_bias_walk);
    i.get("accel_bias_walk", o.imu.accel_bias_walk);
    i.getVec3("initial_gyro_bias", o.imu.initial_gyro_bias);
    i.getVec3("initial_accel_bias", o.imu.initial_accel_bias);
    i.finish();
  }
  {
    MapReader l(r.child("lidar"), "lidar");
    l.get("enabled", o.lidar.enabled);
    l.get("rate", o.lidar.rate);
    l.get("rings", o.lidar.rings);
    l.get("columns", o.lidar.columns);
    l.get("min_elevation_deg", o.lidar.min_elevation_deg);
    l.get("max_elevation_deg", o.lidar.max_elevation_deg);
    l.get("min_range", o.lidar.min_range);
    l.get("max_range", o.lidar.max_range);
    l.get("range_noise", o.lidar.range_noise);
    l.get("intensity_noise", o.lidar.intensity_noise);
    l.get("ring_firing_interval", o.lidar.ring_firing_interval);
    l.get("motion_distortion", o.lidar.motion_distortion);
    l.finish();
  }
  {
    MapReader c(r.child("camera"), "camera");
    std::string mode = "stereo";
    c.get("enabled", o.camera.enabled);
    c.get("mode", mode);
    if (mode == "stereo") o.camera.mode = CameraMode::Stereo;
    else if (mode == "rgbd") o.camera.mode = CameraMode::Rgbd;
    else throw std::runtime_error("camera.mode: '" + mode + "' (expected stereo or rgbd)");
    c.get("rate", o.camera.rate);
    c.get("width", o.camera.width);
    c.get("height", o.camera.height);
    c.get("fx", o.camera.fx);
    c.get("fy", o.camera.fy);
    c.get("cx", o.camera.cx);
    c.get("cy", o.camera.cy);
    c.get("baseline", o.camera.baseline);
    c.get("pixel_noise", o.camera.pixel_noise);
    c.get("exposure", o.camera.exposure);
    c.get("depth_min", o.camera.depth_min);
    c.get("depth_max", o.camera.depth_max);
    c.get("depth_noise", o.camera.depth_noise);
    c.get("threads", o.camera.threads);
    c.finish();
  }
  {
    MapReader w(r.child("wheel"), "wheel");
    w.get("enabled", o.wheel.enabled);
    w.get("rate", o.wheel.rate);
    w.get("linear_noise", o.wheel.linear_noise);
    w.get("angular_noise", o.wheel.angular_noise);
    w.get("slip", o.wheel.slip);
    w.finish();
  }
  {
    MapReader e(r.child("extrinsics"), "extrinsics");
    o.extrinsics.T_base_imu = readPose(e.child("imu"), "extrinsics.imu", o.extrinsics.T_base_imu);
    o.extrinsics.T_base_lidar =
        readPose(e.child("lidar"), "extrinsics.lidar", o.extrinsics.T_base_lidar);
    o.extrinsics.T_base_camera =
        readPose(e.child("camera"), "extrinsics.camera", o.extrinsics.T_base_camera);
    e.finish();
  }
  const YAML::Node faults = r.child("faults");
  if (MapReader::present(faults)) {
    if (!faults.IsSequence()) throw std::runtime_error("faults: expected a list");
    for (std::size_t k = 0; k < faults.size(); ++k) {
      MapReader f(faults[k], "faults[" + std::to_string(k) + "]");
      FaultSpec spec;
      std::string kind, sensor;
      f.get("kind", kind);
      f.get("sensor", sensor);
      if (kind.empty()) throw std::runtime_error("faults[" + std::to_string(k) + "]: missing kind");
      spec.kind = faultKindFromString(kind);
      if (sensor.empty()) sensor = spec.kind == FaultKind::Crowd ? "world" : "camera";
      spec.sensor = normaliseSensor(sensor);
      f.get("start", spec.start);
      f.get("end", spec.end);
      f.get("magnitude", spec.magnitude);
      f.finish();
      o.faults.push_back(spec);
    }
  }
  r.finish();
  const std::string problems = o.validate();
  if (!problems.empty()) throw std::runtime_error("scenario '" + o.name + "' is invalid:\n" + problems);
  return o;
}

}  // namespace

FaultKind faultKindFromString(const std::string& n) {
  constexpr FaultKind kinds[] = {
      FaultKind::Dropout, FaultKind::Fog,        FaultKind::Darkness, FaultKind::Glare,
      FaultKind::Blur,    FaultKind::Occlusion,  FaultKind::Frozen,   FaultKind::NoiseBurst,
      FaultKind::BiasJump, FaultKind::TimeOffset, FaultKind::Crowd};
  for (FaultKind k : kinds)
    if (n == faultKindName(k)) return k;
  throw std::runtime_error("faults: unknown kind '" + n + "'");
}

const char* faultKindName(FaultKind kind) {
  switch (kind) {
    case FaultKind::Dropout: return "dropout";
    case FaultKind::Fog: return "fog";
    case FaultKind::Darkness: return "darkness";
    case FaultKind::Glare: return "glare";
    case FaultKind::Blur: return "blur";
    case FaultKind::Occlusion: return "occlusion";
    case FaultKind::Frozen: return "frozen";
    case FaultKind::NoiseBurst: return "noise_burst";
    case FaultKind::BiasJump: return "bias_jump";
    case FaultKind::TimeOffset: return "time_offset";
    case FaultKind::Crowd: return "crowd";
  }
  return "unknown";
}

const char* worldTypeName(WorldType type) {
  switch (type) {
    case WorldType::IndoorHall: return "indoor_hall";
    case WorldType::OutdoorPark: return "outdoor_park";
    case WorldType::Corridor: return "corridor";
  }
  return "unknown";
}

Pose3 poseFromXyzRpy(const Vec3& xyz, const Vec3& rpy) {
  Pose3 T = Pose3::Identity();
  T.linear() = (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
                   .toRotationMatrix();
  T.translation() = xyz;
  return T;
}

ExtrinsicsOptions defaultExtrinsics() {
  ExtrinsicsOptions e;
  e.T_base_imu = poseFromXyzRpy(Vec3(-0.05, 0.0, 0.10), Vec3::Zero());
  e.T_base_lidar = poseFromXyzRpy(Vec3(0.0, 0.0, 0.40), Vec3::Zero());
  // Optical frame: z forward (= base x), x right (= -base y), y down (= -base z).
  e.T_base_camera = poseFromXyzRpy(Vec3(0.20, 0.06, 0.25), Vec3(-M_PI / 2, 0.0, -M_PI / 2));
  return e;
}

std::string WorldOptions::validate() const {
  std::ostringstream os;
  check(os, moving_objects >= 0 && moving_objects <= 200, "world.moving_objects must be in [0, 200]");
  check(os, std::isfinite(moving_speed) && moving_speed >= 0.0 && moving_speed < 10.0,
        "world.moving_speed must be in [0, 10) m/s");
  check(os, std::isfinite(clearance) && clearance >= 0.3 && clearance < 10.0,
        "world.clearance must be in [0.3, 10) m");
  return os.str();
}

std::string TrajectoryOptions::validate() const {
  std::ostringstream os;
  check(os, std::isfinite(speed) && speed >= 0.1 && speed <= 10.0, "trajectory.speed must be in [0.1, 10] m/s");
  check(os, std::isfinite(radius_x) && radius_x >= 1.0 && radius_x <= 200.0,
        "trajectory.radius_x must be in [1, 200] m");
  check(os, std::isfinite(radius_y) && radius_y >= 1.0 && radius_y <= 200.0,
        "trajectory.radius_y must be in [1, 200] m");
  check(os, std::isfinite(center_x) && std::isfinite(center_y) && std::isfinite(start_x),
        "trajectory.center_x/center_y/start_x must be finite");
  check(os, std::isfinite(height) && height >= 0.05 && height <= 20.0, "trajectory.height must be in [0.05, 20] m");
  check(os, std::isfinite(wobble) && wobble >= 0.0 && wobble <= 2.0, "trajectory.wobble must be in [0, 2]");
  check(os, std::isfinite(attitude_amplitude) && attitude_amplitude >= 0.0 && attitude_amplitude <= 0.6,
        "trajectory.attitude_amplitude must be in [0, 0.6] rad");
  return os.str();
}

std::string ImuOptions::validate() const {
  std::ostringstream os;
  check(os, std::isfinite(rate) && rate >= 10.0 && rate <= 2000.0, "imu.rate must be in [10, 2000] Hz");
  check(os, std::isfinite(gyro_noise_density) && gyro_noise_density >= 0.0, "imu.gyro_noise_density must be >= 0");
  check(os, std::isfinite(accel_noise_density) && accel_noise_density >= 0.0, "imu.accel_noise_density must be >= 0");
  check(os, std::isfinite(gyro_bias_walk) && gyro_bias_walk >= 0.0, "imu.gyro_bias_walk must be >= 0");
  check(os, std::isfinite(accel_bias_walk) && accel_bias_walk >= 0.0, "imu.accel_bias_walk must be >= 0");
  check(os, initial_gyro_bias.allFinite() && initial_accel_bias.allFinite(), "imu initial biases must be finite");
  return os.str();
}

std::string LidarOptions::validate() const {
  std::ostringstream os;
  check(os, std::isfinite(rate) && rate >= 1.0 && rate <= 50.0, "lidar.rate must be in [1, 50] Hz");
  check(os, rings >= 1 && rings <= 128, "lidar.rings must be in [1, 128]");
  check(os, columns >= 8 && columns <= 10000, "lidar.columns must be in [8, 10000]");
  check(os, std::isfinite(min_elevation_deg) && std::isfinite(max_elevation_deg) &&
                min_elevation_deg >= -89.0 && max_elevation_deg <= 89.0 &&
                (rings == 1 ? min_elevation_deg <= max_elevation_deg : min_elevation_deg < max_elevation_deg),
        "lidar elevations must satisfy -89 <= min_elevation_deg < max_elevation_deg <= 89");
  check(os, finitePositive(min_range) && std::isfinite(max_range) && max_range > min_range && max_range <= 1000.0,
        "lidar ranges must satisfy 0 < min_range < max_range <= 1000 m");
  check(os, std::isfinite(range_noise) && range_noise >= 0.0 && range_noise < 1.0, "lidar.range_noise must be in [0, 1) m");
  check(os, std::isfinite(intensity_noise) && intensity_noise >= 0.0, "lidar.intensity_noise must be >= 0");
  check(os, std::isfinite(ring_firing_interval) && ring_firing_interval >= 0.0 &&
                ring_firing_interval * rings < 1.0 / (rate * columns) + 1e-12,
        "lidar.ring_firing_interval * rings must not exceed the column period");
  return os.str();
}

std::string CameraOptions::validate() const {
  std::ostringstream os;
  check(os, std::isfinite(rate) && rate >= 1.0 && rate <= 100.0, "camera.rate must be in [1, 100] Hz");
  check(os, width >= 16 && width <= 4096 && height >= 16 && height <= 4096,
        "camera.width/height must be in [16, 4096] px");
  check(os, finitePositive(fx) && finitePositive(fy), "camera.fx/fy must be > 0");
  check(os, std::isfinite(cx) && std::isfinite(cy) && cx < width && cy < height,
        "camera.cx/cy must be finite and inside the image (negative: centre)");
  check(os, std::isfinite(baseline) && (mode == CameraMode::Rgbd || (baseline > 0.0 && baseline < 2.0)),
        "camera.baseline must be in (0, 2) m for stereo");
  check(os, std::isfinite(pixel_noise) && pixel_noise >= 0.0 && pixel_noise < 50.0, "camera.pixel_noise must be in [0, 50)");
  check(os, finitePositive(exposure) && exposure < 20.0, "camera.exposure must be in (0, 20)");
  check(os, finitePositive(depth_min) && std::isfinite(depth_max) && depth_max > depth_min,
        "camera depth range must satisfy 0 < depth_min < depth_max");
  check(os, std::isfinite(depth_noise) && depth_noise >= 0.0, "camera.depth_noise must be >= 0");
  check(os, threads >= 1 && threads <= 16, "camera.threads must be in [1, 16]");
  return os.str();
}

std::string WheelOptions::validate() const {
  std::ostringstream os;
  check(os, std::isfinite(rate) && rate >= 1.0 && rate <= 1000.0, "wheel.rate must be in [1, 1000] Hz");
  check(os, std::isfinite(linear_noise) && linear_noise >= 0.0, "wheel.linear_noise must be >= 0");
  check(os, std::isfinite(angular_noise) && angular_noise >= 0.0, "wheel.angular_noise must be >= 0");
  check(os, std::isfinite(slip) && slip >= 0.0 && slip < 0.5, "wheel.slip must be in [0, 0.5)");
  return os.str();
}

std::string ScenarioOptions::validate() const {
  std::ostringstream os;
  check(os, std::isfinite(duration) && duration > 0.0 && duration <= 3600.0, "duration must be in (0, 3600] s");
  check(os, std::isfinite(ground_truth_rate) && ground_truth_rate >= 1.0 && ground_truth_rate <= 1000.0,
        "ground_truth_rate must be in [1, 1000] Hz");
  os << world.validate() << trajectory.validate() << imu.validate() << lidar.validate()
     << camera.validate() << wheel.validate();
  for (std::size_t k = 0; k < faults.size(); ++k) {
    const FaultSpec& f = faults[k];
    const std::string w = "faults[" + std::to_string(k) + "] (" + faultKindName(f.kind) + "): ";
    check(os, std::isfinite(f.start) && std::isfinite(f.end) && f.start >= 0.0 && f.end > f.start,
          w + "needs 0 <= start < end");
    check(os, std::isfinite(f.magnitude), w + "magnitude must be finite");
    switch (f.kind) {
      case FaultKind::Fog: check(os, f.magnitude > 0.0, w + "magnitude (visibility) must be > 0 m");
        check(os, f.sensor == "lidar", w + "applies to lidar"); break;
      case FaultKind::Darkness: check(os, f.magnitude > 0.0 && f.magnitude < 1.0, w + "magnitude must be in (0,1)");
        check(os, f.sensor == "camera", w + "applies to camera"); break;
      case FaultKind::Glare: check(os, f.magnitude > 0.0 && f.magnitude <= 1.0, w + "magnitude must be in (0,1]");
        check(os, f.sensor == "camera", w + "applies to camera"); break;
      case FaultKind::Blur: check(os, f.magnitude > 0.0 && f.magnitude <= 30.0, w + "magnitude must be in (0,30] px");
        check(os, f.sensor == "camera", w + "applies to camera"); break;
      case FaultKind::Occlusion: check(os, f.magnitude > 0.0 && f.magnitude < 1.0, w + "magnitude must be in (0,1)");
        check(os, f.sensor == "camera", w + "applies to camera"); break;
      case FaultKind::Frozen: check(os, f.sensor == "camera" || f.sensor == "lidar", w + "applies to camera or lidar"); break;
      case FaultKind::NoiseBurst: check(os, f.magnitude >= 1.0 && f.magnitude <= 1000.0, w + "magnitude must be in [1,1000]");
        check(os, f.sensor == "imu" || f.sensor == "lidar" || f.sensor == "camera" || f.sensor == "wheel", w + "needs a sensor"); break;
      case FaultKind::BiasJump: check(os, std::abs(f.magnitude) <= 20.0, w + "|magnitude| must be <= 20 m/s^2");
        check(os, f.sensor == "imu", w + "applies to imu"); break;
      case FaultKind::TimeOffset: check(os, std::abs(f.magnitude) <= 1.0, w + "|magnitude| must be <= 1 s");
        check(os, f.sensor != "world", w + "needs a sensor"); break;
      case FaultKind::Crowd: check(os, f.magnitude >= 1.0 && f.magnitude <= 100.0, w + "magnitude (people) must be in [1,100]"); break;
      case FaultKind::Dropout: check(os, f.sensor != "world", w + "needs a sensor"); break;
    }
  }
  return os.str();
}

ScenarioOptions loadScenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("loadScenario: cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return parseScenario(ss.str());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

ScenarioOptions parseScenario(const std::string& yaml_text) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(std::string("YAML syntax error: ") + e.what());
  }
  return parseRoot(root);
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
