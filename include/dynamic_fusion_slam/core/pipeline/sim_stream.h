/**
 * @file sim_stream.h
 * @brief The simulator's stream into a Pipeline, as the offline runner, the demo and the
 * fusion benchmark all use it: IMU rotated into the body frame, wheel odometry as increments,
 * LiDAR sweeps and camera frames through the pipeline's own front-ends, ground truth kept.
 * Plus the recording of the estimator's inputs, so several estimator configurations can be
 * run on exactly the same front-end measurements (like-for-like comparisons).
 */
#pragma once

#include "dynamic_fusion_slam/core/eval/covariance_io.h"
#include "dynamic_fusion_slam/core/eval/recovery.h"
#include "dynamic_fusion_slam/core/fusion/estimator.h"
#include "dynamic_fusion_slam/core/fusion/odometry_increment.h"
#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"
#include "dynamic_fusion_slam/core/pipeline/pipeline.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include <memory>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// The preintegration noise model matching a scenario's IMU (densities, bias random walks).
PreintegrationOptions simImuNoise(const sim::ImuOptions& imu);

/// Fault windows of a scenario (every fault, also world ones such as crowds) [s, sim clock].
std::vector<eval::FaultWindow> simFaultWindows(const sim::ScenarioOptions& so);

/// Front-ends the stream drives.
struct SimFrontEnds {
  bool lidar = true;
  bool lidar_deskew = true;
  std::string visual = "stereo";  ///< "stereo", "rgbd" or "" (no camera)
  bool wheel = true;
  double epoch = 0.0;              ///< added to every stamp (simulate's bags use 1000 s)
};

/**
 * Sets up @p pipeline's front-ends for @p simulator's rig (LiDAR with simLidarOptions, the
 * visual front-end with makeSimVisualOdometry) as @p fe says; "" on success, else why.
 * Call it with the scenario already adjusted (sensors enabled / disabled, camera mode).
 */
std::string configureSimFrontEnds(Pipeline& pipeline, const sim::Simulator& simulator,
                                  const SimFrontEnds& fe);

/// The sink: the simulator's messages into the pipeline (see the file comment).
class SimStreamSink : public sim::SimSink {
 public:
  SimStreamSink(Pipeline& pipeline, const sim::SensorRig& rig, const SimFrontEnds& fe);
  void onImu(const ImuSample& sample) override;
  void onWheelOdom(const sim::WheelOdom& w) override;
  void onStereo(const sim::StereoFrame& f) override;
  void onRgbd(const sim::RgbdFrame& f) override;
  void onLidar(const sim::LidarScan& s) override;
  void onGroundTruth(const NavState& s) override;

  long imu = 0, odom = 0;
  Trajectory ground_truth;           ///< base_link in world, stamps + epoch
  std::vector<NavState> ground_truth_states;

 private:
  Pipeline& pipeline_;
  Mat3 R_base_imu_;
  SimFrontEnds fe_;
  OdometryReading last_;
  bool have_last_ = false;
};

/// One input of an estimator, in arrival order.
struct RecordedInput {
  bool imu = true;
  ImuSample sample;
  SensorMeasurement measurement;
};

/**
 * An Estimator that only records what it is given (refusing nothing), for a Pipeline whose
 * front-end measurements are to be replayed into several estimators.
 */
class RecordingEstimator : public Estimator {
 public:
  explicit RecordingEstimator(std::vector<RecordedInput>* out) : out_(out) {}
  void setInitialState(const NavState&) override {}
  bool addImu(const ImuSample& s, std::string*) override;
  bool addMeasurement(const SensorMeasurement& m, std::string*) override;
  bool hasState() const override { return false; }
  NavState state() const override { return NavState(); }
  Mat6 poseCovariance() const override { return Mat6::Identity(); }
  FusionStatus status() const override { return FusionStatus(); }
  std::string name() const override { return "recorder"; }

 private:
  std::vector<RecordedInput>* out_;
};

/// What a replay produced.
struct ReplayResult {
  Trajectory trajectory;              ///< the state whenever its time advanced past the period
  /// The estimator's 3x3 position covariance at each trajectory stamp (same order).
  std::vector<eval::StampedCovariance> covariances;
  std::vector<FusionStatus> status;   ///< after each accepted measurement
  long refused = 0;
};

/**
 * Feeds @p inputs into @p estimator in order (after setInitialState(@p initial) when given)
 * and records the trajectory at most every @p period seconds (0: every time it advances).
 */
ReplayResult replayInputs(const std::vector<RecordedInput>& inputs, Estimator& estimator,
                          const NavState* initial, double period = 0.0);

}  // namespace core
}  // namespace dynamic_fusion_slam
