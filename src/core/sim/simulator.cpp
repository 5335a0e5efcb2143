#include "dynamic_fusion_slam/core/sim/simulator.h"

#include "dynamic_fusion_slam/core/sim/world_builder.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

namespace {

/// splitmix64: independent sub-seeds from the scenario seed.
std::uint64_t subSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

const ScenarioOptions& validated(const ScenarioOptions& s) {
  const std::string problems = s.validate();
  if (!problems.empty()) throw std::runtime_error("Simulator: invalid scenario '" + s.name + "':\n" + problems);
  return s;
}

SensorRig makeRig(const ScenarioOptions& s) {
  SensorRig rig;
  rig.T_base_imu = s.extrinsics.T_base_imu;
  rig.T_base_lidar = s.extrinsics.T_base_lidar;
  rig.T_base_camera = s.extrinsics.T_base_camera;
  const CameraOptions& c = s.camera;
  rig.camera.fx = c.fx;
  rig.camera.fy = c.fy;
  rig.camera.cx = c.cx < 0.0 ? 0.5 * (c.width - 1) : c.cx;
  rig.camera.cy = c.cy < 0.0 ? 0.5 * (c.height - 1) : c.cy;
  rig.camera.width = c.width;
  rig.camera.height = c.height;
  rig.camera.baseline = c.mode == CameraMode::Stereo ? c.baseline : 0.0;
  return rig;
}

double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

}  // namespace

Simulator::Simulator(const ScenarioOptions& scenario)
    : scenario_(validated(scenario)),
      rig_(makeRig(scenario)),
      ground_(groundForScenario(scenario)),
      faults_(scenario.faults),
      imu_(scenario.imu, rig_.T_base_imu, subSeed(scenario.seed, 1)),
      lidar_(scenario.lidar, rig_.T_base_lidar, subSeed(scenario.seed, 2)),
      camera_(rig_.camera, scenario.camera.pixel_noise, scenario.camera.threads, subSeed(scenario.seed, 3)),
      wheel_(scenario.wheel, subSeed(scenario.seed, 4)),
      depth_rng_(subSeed(scenario.seed, 5)) {
  trajectory_ = std::make_unique<SimTrajectory>(scenario_.trajectory, ground_, subSeed(scenario_.seed, 6));
  world_ = std::make_unique<World>();
  buildWorld(scenario_, *trajectory_, ground_, *world_);
}

NavState Simulator::groundTruth(double t) const {
  const TrajectoryState s = trajectory_->state(t);
  NavState n;
  n.t = t;
  n.pose = s.T_world_base;
  n.velocity = s.velocity;
  n.gyro_bias = imu_.gyroBias();
  n.accel_bias = imu_.accelBias();
  return n;
}

double Simulator::timeOffset(const std::string& sensor, double t) const {
  const FaultSpec* f = faults_.active(FaultKind::TimeOffset, sensor, t);
  return f != nullptr ? f->magnitude : 0.0;
}

LidarScan Simulator::lidarScan(double t_start) { return lidar_.scan(*world_, *trajectory_, t_start); }

StereoFrame Simulator::stereoFrame(double t, double exposure_factor) {
  StereoFrame f;
  f.stamp = t;
  const Pose3 T_wb = trajectory_->pose(t);
  const double exposure = scenario_.camera.exposure * exposure_factor;
  camera_.render(*world_, T_wb * rig_.T_base_camera, t, exposure, f.left, &f.left_depth);
  camera_.render(*world_, T_wb * rig_.T_base_camera_right(), t, exposure, f.right, nullptr);
  return f;
}

RgbdFrame Simulator::rgbdFrame(double t, double exposure_factor) {
  RgbdFrame f;
  f.stamp = t;
  const Pose3 T_wb = trajectory_->pose(t);
  // The image sees the whole scene (as the stereo images do); only the depth is limited to
  // [depth_min, depth_max] below. (Rendering with max_distance = 1.5 depth_max made every
  // surface beyond it black in the image, with a false edge that moves with the camera.)
  camera_.render(*world_, T_wb * rig_.T_base_camera, t, scenario_.camera.exposure * exposure_factor, f.image,
                 &f.depth);
  const CameraOptions& c = scenario_.camera;
  std::normal_distribution<float> N(0.f, 1.f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < f.depth.rows; ++v) {
    float* row = f.depth.ptr<float>(v);
    for (int u = 0; u < f.depth.cols; ++u) {
      float z = row[u];
      if (std::isfinite(z) && c.depth_noise > 0.0) z += static_cast<float>(c.depth_noise * z * z) * N(depth_rng_);
      row[u] = (std::isfinite(z) && z >= c.depth_min && z <= c.depth_max) ? z : nan;
    }
  }
  return f;
}

LidarScan Simulator::castSweep(double t0) {
  LidarEffects fx;
  if (const FaultSpec* f = faults_.active(FaultKind::Fog, "lidar", t0)) fx.fog_visibility = f->magnitude;
  if (const FaultSpec* f = faults_.active(FaultKind::NoiseBurst, "lidar", t0)) fx.noise_scale = f->magnitude;
  return lidar_.scan(*world_, *trajectory_, t0, fx);
}

void Simulator::launchLidar(double t0) {
  if (pending_t0_ >= 0.0) return;
  if (faults_.isActive(FaultKind::Dropout, "lidar", t0)) return;
  if (faults_.isActive(FaultKind::Frozen, "lidar", t0) && have_last_scan_) return;
  pending_t0_ = t0;
  pending_scan_ = std::async(std::launch::async, [this, t0]() {
    const auto start = std::chrono::steady_clock::now();
    LidarScan s = castSweep(t0);
    pending_seconds_ = seconds(start);
    return s;
  });
}

void Simulator::processLidar(double t0, SimSink& sink, SimStats& stats) {
  if (faults_.isActive(FaultKind::Dropout, "lidar", t0)) return;
  const double offset = timeOffset("lidar", t0);
  if (faults_.isActive(FaultKind::Frozen, "lidar", t0) && have_last_scan_) {
    LidarScan s = last_scan_;
    s.stamp = t0 + offset;
    sink.onLidar(s);
    ++stats.lidar;
    return;
  }
  LidarScan scan;
  if (pending_t0_ == t0 && pending_scan_.valid()) {
    scan = pending_scan_.get();
    stats.lidar_seconds += pending_seconds_;
  } else {
    const auto start = std::chrono::steady_clock::now();
    scan = castSweep(t0);
    stats.lidar_seconds += seconds(start);
  }
  pending_t0_ = -1.0;
  scan.stamp = t0 + offset;
  last_scan_ = scan;
  have_last_scan_ = true;
  sink.onLidar(scan);
  ++stats.lidar;
}

void Simulator::processCamera(double t, SimSink& sink, SimStats& stats) {
  if (faults_.isActive(FaultKind::Dropout, "camera", t)) return;
  const double offset = timeOffset("camera", t);
  const bool stereo = scenario_.camera.mode == CameraMode::Stereo;
  if (faults_.isActive(FaultKind::Frozen, "camera", t) && have_last_camera_) {
    if (stereo) {
      StereoFrame f = last_stereo_;
      f.stamp = t + offset;
      sink.onStereo(f);
      ++stats.stereo;
    } else {
      RgbdFrame f = last_rgbd_;
      f.stamp = t + offset;
      sink.onRgbd(f);
      ++stats.rgbd;
    }
    return;
  }
  double exposure_factor = 1.0;
  if (const FaultSpec* f = faults_.active(FaultKind::Darkness, "camera", t)) exposure_factor = f->magnitude;
  const auto start = std::chrono::steady_clock::now();
  auto post = [&](cv::Mat& img, double shift) {
    if (const FaultSpec* f = faults_.active(FaultKind::Glare, "camera", t))
      applyGlare(img, f->magnitude, 0.7 * img.cols - shift, 0.3 * img.rows);
    if (const FaultSpec* f = faults_.active(FaultKind::Blur, "camera", t)) applyBlur(img, f->magnitude);
    if (const FaultSpec* f = faults_.active(FaultKind::Occlusion, "camera", t)) applyOcclusion(img, f->magnitude);
  };
  if (stereo) {
    StereoFrame f = stereoFrame(t, exposure_factor);
    post(f.left, 0.0);
    post(f.right, 8.0);
    f.stamp = t + offset;
    stats.camera_seconds += seconds(start);
    sink.onStereo(f);
    last_stereo_ = f;
    ++stats.stereo;
  } else {
    RgbdFrame f = rgbdFrame(t, exposure_factor);
    post(f.image, 0.0);
    f.stamp = t + offset;
    stats.camera_seconds += seconds(start);
    sink.onRgbd(f);
    last_rgbd_ = f;
    ++stats.rgbd;
  }
  have_last_camera_ = true;
}

SimStats Simulator::run(SimSink& sink) {
  SimStats stats;
  enum Stream { kGt = 0, kImu, kWheel, kLidar, kCamera, kStreams };
  const ScenarioOptions& s = scenario_;
  const double rates[kStreams] = {s.ground_truth_rate, s.imu.rate, s.wheel.rate, s.lidar.rate, s.camera.rate};
  const bool enabled[kStreams] = {true, s.imu.enabled, s.wheel.enabled, s.lidar.enabled, s.camera.enabled};
  long long index[kStreams] = {0, 0, 0, 0, 0};
  const double eps = 1e-9;
  // Availability time of the next message of each stream; +inf when done.
  auto next = [&](int k) {
    if (!enabled[k]) return std::numeric_limits<double>::infinity();
    const double stamp = index[k] / rates[k];
    const double avail = k == kLidar ? stamp + 1.0 / rates[k] : stamp;
    return avail <= s.duration + eps ? avail : std::numeric_limits<double>::infinity();
  };
  for (;;) {
    int best = -1;
    double best_t = std::numeric_limits<double>::infinity();
    for (int k = 0; k < kStreams; ++k) {
      const double tk = next(k);
      if (tk < best_t - 1e-12) {
        best_t = tk;
        best = k;
      }
    }
    if (best < 0) break;
    // Cast the next sweep in the background as soon as it has started.
    if (enabled[kLidar] && next(kLidar) < std::numeric_limits<double>::infinity()) {
      const double sweep_start = index[kLidar] / rates[kLidar];
      if (sweep_start <= best_t + eps) launchLidar(sweep_start);
    }
    const double stamp = index[best] / rates[best];
    ++index[best];
    switch (best) {
      case kGt:
        sink.onGroundTruth(groundTruth(stamp));
        ++stats.ground_truth;
        break;
      case kImu: {
        double scale = 1.0;
        Vec3 bg = Vec3::Zero(), ba = Vec3::Zero();
        if (const FaultSpec* f = faults_.active(FaultKind::NoiseBurst, "imu", stamp)) scale = f->magnitude;
        if (const FaultSpec* f = faults_.active(FaultKind::BiasJump, "imu", stamp)) {
          ba = Vec3(f->magnitude, 0.0, 0.0);
          bg = Vec3(0.0, 0.0, 0.02 * f->magnitude);
        }
        ImuSample m = imu_.sample(trajectory_->state(stamp), scale, bg, ba);
        if (faults_.isActive(FaultKind::Dropout, "imu", stamp)) break;
        m.t = stamp + timeOffset("imu", stamp);
        sink.onImu(m);
        ++stats.imu;
        break;
      }
      case kWheel: {
        double scale = 1.0;
        if (const FaultSpec* f = faults_.active(FaultKind::NoiseBurst, "wheel", stamp)) scale = f->magnitude;
        WheelOdom w = wheel_.sample(trajectory_->state(stamp), scale);
        if (faults_.isActive(FaultKind::Dropout, "wheel", stamp)) break;
        w.stamp = stamp + timeOffset("wheel", stamp);
        sink.onWheelOdom(w);
        ++stats.wheel;
        break;
      }
      case kLidar:
        processLidar(stamp, sink, stats);
        break;
      case kCamera:
        processCamera(stamp, sink, stats);
        break;
      default:
        break;
    }
  }
  return stats;
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
