/**
 * @file offline_runner.cpp
 * @brief Runs the estimator on a bag as fast as the computation allows, through the same
 * core objects as the nodelets, and writes the TUM trajectory, per-frame latencies and the
 * weights/health log.
 *
 *   offline_runner --bag in.bag --out /tmp/run [--estimator dead_reckoning]
 *                  [--source imu|odometry|imu_odometry] [--no-odom] [--duration S]
 *   offline_runner --scenario scenarios/indoor_hall.yaml --out /tmp/run [--duration S] ...
 *   [--visual stereo|rgbd]  runs the visual front-end in the pipeline on the bag's camera
 *                           topics (camera model from camera_info + /tf_static) or on the
 *                           simulator's camera (rendering enabled); e.g. stereo-only odometry:
 *                           --visual stereo --source odometry --sensor stereo
 *   [--lidar [--lidar-rings N] [--lidar-no-deskew] [--lidar-imu-guess]]  runs the LiDAR front-end in the pipeline on the bag's
 *                           /points_raw (extrinsic from /tf_static) or on the simulator's
 *                           LiDAR; e.g. LiDAR-only odometry: --lidar --source odometry --sensor lidar
 *
 * writes /tmp/run.tum, /tmp/run_latency.csv and /tmp/run_status.csv; with --scenario the
 * simulator streams straight into the pipeline (no bag on disk, stamps as `simulate` writes
 * them) and the ground truth is written to /tmp/run.gt.tum.
 */
#include "dynamic_fusion_slam/core/eval/tum_io.h"
#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"
#include "dynamic_fusion_slam/core/fusion/odometry_increment.h"
#include "dynamic_fusion_slam/core/pipeline/sim_stream.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "dynamic_fusion_slam/core/pipeline/pipeline.h"
#include "dynamic_fusion_slam/core/pipeline/sim_lidar.h"
#include "dynamic_fusion_slam/core/pipeline/sim_visual.h"
#include "dynamic_fusion_slam/ros/bag_input.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

namespace dfs = dynamic_fusion_slam;

namespace {

/// The simulator's stream into the pipeline: IMU rotated into the body frame, wheel odometry
/// as increments, ground truth kept; stamps shifted by the epoch `simulate` uses for bags.
class StreamSink : public dfs::core::sim::SimSink {
 public:
  StreamSink(dfs::core::Pipeline& pipeline, const dfs::core::Pose3& T_base_imu, double epoch,
             bool use_odom)
      : pipeline_(pipeline), R_base_imu_(T_base_imu.linear()), epoch_(epoch), use_odom_(use_odom) {}

  void onImu(const dfs::core::ImuSample& sample) override {
    dfs::core::ImuSample s = sample;
    s.t += epoch_;
    s.gyro = R_base_imu_ * s.gyro;
    s.accel = R_base_imu_ * s.accel;
    ++imu;
    pipeline_.addImu(s);
  }
  void onWheelOdom(const dfs::core::sim::WheelOdom& w) override {
    if (!use_odom_) return;
    dfs::core::OdometryReading r;
    r.t = w.stamp + epoch_;
    r.pose = w.T_odom_base;
    r.covariance = w.pose_covariance;
    ++odom;
    if (have_last_) pipeline_.addMeasurement(dfs::core::odometryIncrement(last_, r, "wheel_odom"));
    last_ = r;
    have_last_ = true;
  }
  void onStereo(const dfs::core::sim::StereoFrame& f) override {
    pipeline_.addStereo(f.stamp + epoch_, f.left, f.right);
  }
  void onRgbd(const dfs::core::sim::RgbdFrame& f) override {
    pipeline_.addRgbd(f.stamp + epoch_, f.image, f.depth);
  }
  void onLidar(const dfs::core::sim::LidarScan& s) override {
    pipeline_.addLidarSweep(dfs::core::sweepFromSim(s, epoch_));
  }
  void onGroundTruth(const dfs::core::NavState& s) override {
    ground_truth.push_back({s.t + epoch_, s.pose});
  }

  long imu = 0, odom = 0;
  dfs::core::Trajectory ground_truth;

 private:
  dfs::core::Pipeline& pipeline_;
  dfs::core::Mat3 R_base_imu_;
  double epoch_;
  bool use_odom_;
  dfs::core::OdometryReading last_;
  bool have_last_ = false;
};

void usage() {
  std::cerr << "usage: offline_runner (--bag FILE | --scenario FILE.yaml) --out PREFIX [--estimator NAME]\n"
               "         [--source imu|odometry|imu_odometry] [--sensor ID] [--no-odom]\n"
               "         [--imu-topic T] [--odom-topic T] [--start S] [--duration S]\n"
               "         [--visual stereo|rgbd] [--lidar [--lidar-rings N] [--lidar-no-deskew] [--lidar-imu-guess]]\n"
               "         [--estimator sliding_window [--static] [--imu-noise GYRO ACCEL]]\n"
               "  --estimator dead_reckoning (default) or sliding_window (the adaptive fusion);\n"
               "  --static: sliding_window with every adaptive mechanism off; --imu-noise: white-noise\n"
               "  densities [rad/s/sqrt(Hz)] [m/s^2/sqrt(Hz)] (default: the scenario's IMU).\n";
}
}  // namespace

int main(int argc, char** argv) {
  std::string bag, out, scenario;
  dfs::core::EstimatorOptions est;
  dfs::BagInputOptions in;
  int lidar_rings = 16;
  bool lidar_deskew = true;
  bool lidar_imu_guess = false;
  bool static_fusion = false;    // sliding_window with every adaptive mechanism off
  bool imu_noise_given = false;  // else: the scenario's IMU (--scenario) or the defaults
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--bag" && has) bag = argv[++i];
    else if (a == "--scenario" && has) scenario = argv[++i];
    else if (a == "--out" && has) out = argv[++i];
    else if (a == "--estimator" && has) est.name = argv[++i];
    else if (a == "--source" && has) {
      if (!dfs::core::parseDeadReckoningSource(argv[++i], est.dead_reckoning.source)) {
        std::cerr << "unknown --source " << argv[i] << "\n";
        return 2;
      }
    } else if (a == "--sensor" && has) est.dead_reckoning.odometry_sensor = argv[++i];
    else if (a == "--no-odom") in.use_odom = false;
    else if (a == "--imu-topic" && has) in.imu_topic = argv[++i];
    else if (a == "--odom-topic" && has) in.odom_topic = argv[++i];
    else if (a == "--start" && has) in.start = std::atof(argv[++i]);
    else if (a == "--duration" && has) in.duration = std::atof(argv[++i]);
    else if (a == "--visual" && has) in.visual = argv[++i];
    else if (a == "--lidar") in.lidar = true;
    else if (a == "--lidar-rings" && has) lidar_rings = std::atoi(argv[++i]);
    else if (a == "--lidar-no-deskew") lidar_deskew = false;
    else if (a == "--lidar-imu-guess") lidar_imu_guess = true;
    else if (a == "--static") static_fusion = true;
    else if (a == "--imu-noise" && i + 2 < argc) {
      est.sliding_window.imu.gyro_noise_density = std::atof(argv[++i]);
      est.sliding_window.imu.accel_noise_density = std::atof(argv[++i]);
      imu_noise_given = true;
    }
    else {
      usage();
      return 2;
    }
  }
  if (bag.empty() == scenario.empty() || out.empty()) {
    usage();
    return 2;
  }
  if (static_fusion) est.sliding_window.adaptive = est.sliding_window.adaptive.staticFusion();
  if (!scenario.empty() && !imu_noise_given) {
    try {
      est.sliding_window.imu = dfs::core::simImuNoise(dfs::core::sim::loadScenario(scenario).imu);
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return 2;
    }
  }
  const std::string err = est.validate();
  if (!err.empty()) {
    std::cerr << "invalid estimator options: " << err << "\n";
    return 2;
  }
  if (!in.visual.empty() && in.visual != "stereo" && in.visual != "rgbd") {
    std::cerr << "--visual must be stereo or rgbd\n";
    return 2;
  }
  const bool rgbd = in.visual == "rgbd";
  dfs::core::visual::VisualOdometryOptions vo_options;
  vo_options.sensor_id = rgbd ? "rgbd" : "stereo";
  dfs::core::Pipeline pipeline(dfs::core::makeEstimator(est));
  dfs::BagInputSinks sinks;
  sinks.imu = [&pipeline](const dfs::core::ImuSample& s) { pipeline.addImu(s); };
  sinks.measurement = [&pipeline](const dfs::core::SensorMeasurement& m) {
    pipeline.addMeasurement(m);
  };
  sinks.visual_setup = [&pipeline, &vo_options](const dfs::VisualCameraSetup& setup) {
    std::string why;
    auto vo = dfs::makeVisualOdometry(setup, vo_options, &why);
    if (!vo) {
      std::cerr << "visual front-end not configured: " << why << "\n";
      return false;
    }
    pipeline.setVisualOdometry(std::move(vo));
    return true;
  };
  sinks.lidar_setup = [&pipeline, lidar_rings, lidar_deskew, lidar_imu_guess](const dfs::core::Pose3& T_base_lidar) {
    dfs::core::lidar::LidarOdometryOptions lo;
    lo.preprocess.num_rings = lidar_rings;
    lo.deskew = lidar_deskew;
    lo.imu_velocity_guess = lidar_imu_guess;
    const std::string why =
        pipeline.setLidarOdometry(std::make_unique<dfs::core::lidar::LidarOdometry>(lo), T_base_lidar);
    if (!why.empty()) std::cerr << "lidar front-end not configured: " << why << "\n";
    return why.empty();
  };
  sinks.lidar = [&pipeline](const dfs::core::lidar::LidarSweep& s) { pipeline.addLidarSweep(s); };
  sinks.stereo = [&pipeline](double tl, double tr, const cv::Mat& l, const cv::Mat& r) {
    pipeline.addStereo(tl, tr, l, r);
  };
  sinks.rgbd = [&pipeline](double t, const cv::Mat& image, const cv::Mat& depth) {
    pipeline.addRgbd(t, image, depth);
  };
  const auto t0 = std::chrono::steady_clock::now();
  dfs::BagInputStats stats;
  try {
    if (!bag.empty()) {
      stats = dfs::playBag(bag, in, sinks);
    } else {
      dfs::core::sim::ScenarioOptions so = dfs::core::sim::loadScenario(scenario);
      if (in.duration > 0.0) so.duration = in.duration;
      // The camera is rendered only when a visual front-end runs on it.
      so.camera.enabled = so.camera.enabled && !in.visual.empty();
      if (!in.visual.empty()) {
        so.camera.mode = rgbd ? dfs::core::sim::CameraMode::Rgbd : dfs::core::sim::CameraMode::Stereo;
      }
      so.lidar.enabled = so.lidar.enabled && in.lidar;  // cast only when a front-end runs on it
      dfs::core::sim::Simulator simulator(so);
      if (so.lidar.enabled) {
        dfs::core::lidar::LidarOdometryOptions lo = dfs::core::simLidarOptions(so.lidar);
        lo.deskew = lidar_deskew;
        lo.imu_velocity_guess = lidar_imu_guess;
        const std::string why = pipeline.setLidarOdometry(
            std::make_unique<dfs::core::lidar::LidarOdometry>(lo), simulator.rig().T_base_lidar);
        if (!why.empty()) {
          std::cerr << "lidar front-end not configured: " << why << "\n";
          return 1;
        }
      }
      if (so.camera.enabled) {
        std::string why;
        auto vo = dfs::core::makeSimVisualOdometry(simulator.rig(), rgbd, vo_options, &why,
                                                   so.camera.depth_min, so.camera.depth_max);
        if (!vo) {
          std::cerr << "visual front-end not configured: " << why << "\n";
          return 1;
        }
        pipeline.setVisualOdometry(std::move(vo));
      }
      StreamSink sink(pipeline, simulator.rig().T_base_imu, 1000.0, in.use_odom);
      simulator.run(sink);
      stats.imu = sink.imu;
      stats.odom = sink.odom;
      std::string gerr;
      if (!dfs::core::eval::writeTumFile(out + ".gt.tum", sink.ground_truth, &gerr,
                                         "ground truth of " + so.name)) {
        std::cerr << gerr << "\n";
        return 1;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string werr;
  if (!dfs::core::eval::writeTumFile(out + ".tum", pipeline.trajectory(), &werr,
                                     "offline_runner " + pipeline.estimator().name())) {
    std::cerr << werr << "\n";
    return 1;
  }
  std::ofstream lat(out + "_latency.csv");
  pipeline.writeLatencyCsv(lat);
  std::ofstream st(out + "_status.csv");
  pipeline.writeStatusCsv(st);

  const auto ls = dfs::core::summarise(pipeline.latencies());
  std::printf("estimator        %s\n", pipeline.estimator().name().c_str());
  std::printf("inputs           imu %ld, odometry %ld, measurements %ld\n", stats.imu, stats.odom,
              stats.measurements);
  for (const auto& d : stats.dropped) std::printf("dropped          %s: %ld\n", d.first.c_str(), d.second);
  if (pipeline.hasVisualOdometry()) {
    std::printf("visual           %ld frames, %ld valid measurements\n", pipeline.visualFrames(),
                pipeline.visualValid());
    for (const auto& d : pipeline.visualDrops())
      std::printf("  not valid      %s: %ld\n", d.first.c_str(), d.second);
  }
  if (pipeline.hasLidarOdometry()) {
    std::printf("lidar            %ld sweeps, %ld valid measurements\n", pipeline.lidarSweeps(),
                pipeline.lidarValid());
    for (const auto& d : pipeline.lidarDrops())
      std::printf("  not valid      %s: %ld\n", d.first.c_str(), d.second);
  }
  std::printf("refused          %zu\n", pipeline.rejections().size());
  std::printf("poses            %zu -> %s.tum\n", pipeline.trajectory().size(), out.c_str());
  std::printf("latency [ms]     median %.4f  p99 %.4f  max %.4f over %zu frames\n", ls.median,
              ls.p99, ls.max, ls.count);
  std::printf("wall time [s]    %.3f\n", wall);
  return pipeline.trajectory().empty() ? 1 : 0;
}
