#include "dynamic_fusion_slam/core/pipeline/sim_stream.h"

#include "dynamic_fusion_slam/core/pipeline/sim_lidar.h"
#include "dynamic_fusion_slam/core/pipeline/sim_visual.h"

#include <algorithm>

namespace dynamic_fusion_slam {
namespace core {

PreintegrationOptions simImuNoise(const sim::ImuOptions& imu) {
  PreintegrationOptions o;
  o.gyro_noise_density = imu.gyro_noise_density;
  o.accel_noise_density = imu.accel_noise_density;
  // A zero random walk in the scenario still needs a small one for a well-posed graph.
  o.gyro_random_walk = std::max(imu.gyro_bias_walk, 1e-6);
  o.accel_random_walk = std::max(imu.accel_bias_walk, 1e-5);
  return o;
}

std::vector<eval::FaultWindow> simFaultWindows(const sim::ScenarioOptions& so) {
  std::vector<eval::FaultWindow> w;
  for (const auto& f : so.faults) w.push_back({f.start, f.end});
  std::sort(w.begin(), w.end(),
            [](const eval::FaultWindow& a, const eval::FaultWindow& b) { return a.t0 < b.t0; });
  return w;
}

std::string configureSimFrontEnds(Pipeline& pipeline, const sim::Simulator& simulator,
                                  const SimFrontEnds& fe) {
  const sim::ScenarioOptions& so = simulator.scenario();
  if (fe.lidar && so.lidar.enabled) {
    lidar::LidarOdometryOptions lo = simLidarOptions(so.lidar);
    lo.deskew = fe.lidar_deskew;
    const std::string why = pipeline.setLidarOdometry(std::make_unique<lidar::LidarOdometry>(lo),
                                                      simulator.rig().T_base_lidar);
    if (!why.empty()) return "lidar front-end: " + why;
  }
  if (!fe.visual.empty() && so.camera.enabled) {
    const bool rgbd = fe.visual == "rgbd";
    visual::VisualOdometryOptions vo;
    vo.sensor_id = rgbd ? "rgbd" : "stereo";
    std::string why;
    auto v = makeSimVisualOdometry(simulator.rig(), rgbd, vo, &why, so.camera.depth_min,
                                   so.camera.depth_max);
    if (!v) return "visual front-end: " + why;
    pipeline.setVisualOdometry(std::move(v));
  }
  return "";
}

SimStreamSink::SimStreamSink(Pipeline& pipeline, const sim::SensorRig& rig, const SimFrontEnds& fe)
    : pipeline_(pipeline), R_base_imu_(rig.T_base_imu.linear()), fe_(fe) {}

void SimStreamSink::onImu(const ImuSample& sample) {
  ImuSample s = sample;
  s.t += fe_.epoch;
  s.gyro = R_base_imu_ * sample.gyro;
  s.accel = R_base_imu_ * sample.accel;
  ++imu;
  pipeline_.addImu(s);
}

void SimStreamSink::onWheelOdom(const sim::WheelOdom& w) {
  if (!fe_.wheel) return;
  OdometryReading r;
  r.t = w.stamp + fe_.epoch;
  r.pose = w.T_odom_base;
  r.covariance = w.pose_covariance;
  ++odom;
  if (have_last_) pipeline_.addMeasurement(odometryIncrement(last_, r, "wheel_odom"));
  last_ = r;
  have_last_ = true;
}

void SimStreamSink::onStereo(const sim::StereoFrame& f) {
  pipeline_.addStereo(f.stamp + fe_.epoch, f.left, f.right);
}

void SimStreamSink::onRgbd(const sim::RgbdFrame& f) {
  pipeline_.addRgbd(f.stamp + fe_.epoch, f.image, f.depth);
}

void SimStreamSink::onLidar(const sim::LidarScan& s) {
  pipeline_.addLidarSweep(sweepFromSim(s, fe_.epoch));
}

void SimStreamSink::onGroundTruth(const NavState& s) {
  ground_truth.push_back({s.t + fe_.epoch, s.pose});
  NavState g = s;
  g.t += fe_.epoch;
  // The biases the simulator reports are the IMU's; the estimators see the body frame.
  g.gyro_bias = R_base_imu_ * s.gyro_bias;
  g.accel_bias = R_base_imu_ * s.accel_bias;
  ground_truth_states.push_back(g);
}

bool RecordingEstimator::addImu(const ImuSample& s, std::string*) {
  RecordedInput in;
  in.imu = true;
  in.sample = s;
  out_->push_back(in);
  return true;
}

bool RecordingEstimator::addMeasurement(const SensorMeasurement& m, std::string*) {
  RecordedInput in;
  in.imu = false;
  in.measurement = m;
  out_->push_back(in);
  return true;
}

ReplayResult replayInputs(const std::vector<RecordedInput>& inputs, Estimator& estimator,
                          const NavState* initial, double period) {
  ReplayResult r;
  bool initialised = false;
  const auto record = [&]() {
    if (!estimator.hasState()) return;
    const NavState s = estimator.state();
    if (!r.trajectory.empty() && !(s.t >= r.trajectory.back().t + std::max(period, 1e-9))) return;
    r.trajectory.push_back({s.t, s.pose});
    r.covariances.push_back({s.t, estimator.poseCovariance().topLeftCorner<3, 3>()});
  };
  for (const auto& in : inputs) {
    const double t = in.imu ? in.sample.t : in.measurement.t_start;
    if (initial && !initialised && t >= initial->t) {
      estimator.setInitialState(*initial);
      initialised = true;
    }
    if (initial && !initialised) continue;
    bool ok;
    if (in.imu) {
      ok = estimator.addImu(in.sample, nullptr);
    } else {
      ok = estimator.addMeasurement(in.measurement, nullptr);
      if (ok) r.status.push_back(estimator.status());
    }
    if (!ok) ++r.refused;
    record();
  }
  return r;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
