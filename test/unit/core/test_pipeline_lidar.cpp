// The pipeline's owned LiDAR front-end: simulated sweeps through addLidarSweep reach the
// estimator in the body frame (LiDAR-only dead reckoning composes them and follows the truth),
// latencies are recorded, IMU is buffered for deskew, bad sweeps are counted per reason and
// never break the state, and without a front-end sweeps are counted as dropped.
#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"
#include "dynamic_fusion_slam/core/pipeline/pipeline.h"
#include "dynamic_fusion_slam/core/pipeline/sim_lidar.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

using namespace dynamic_fusion_slam::core;
namespace l = dynamic_fusion_slam::core::lidar;

namespace {

std::unique_ptr<Estimator> lidarDeadReckoning() {
  EstimatorOptions o;
  o.dead_reckoning.source = DeadReckoningOptions::Source::Odometry;
  o.dead_reckoning.odometry_sensor = "lidar";
  return makeEstimator(o);
}

/// IMU rotated into the body frame (as the runner does), sweeps into the pipeline; one bad
/// sweep (all NaN) and one duplicate are injected.
class Sink : public sim::SimSink {
 public:
  Sink(Pipeline& p, const Pose3& T_base_imu) : p_(p), R_(T_base_imu.linear()) {}
  void onImu(const ImuSample& s) override {
    ImuSample b = s;
    b.gyro = R_ * s.gyro;
    b.accel = R_ * s.accel;
    p_.addImu(b);
  }
  void onLidar(const sim::LidarScan& scan) override {
    const l::LidarSweep sweep = sweepFromSim(scan);
    p_.addLidarSweep(sweep);
    if (++n_ == 10) {
      p_.addLidarSweep(sweep);  // duplicate stamp
      l::LidarSweep nan = sweep;
      nan.stamp += 0.05;
      for (auto& q : nan.points) q.x = std::numeric_limits<float>::quiet_NaN();
      p_.addLidarSweep(nan);
    }
  }
  void onGroundTruth(const NavState& s) override { gt.push_back({s.t, s.pose}); }
  Trajectory gt;

 private:
  Pipeline& p_;
  Mat3 R_;
  int n_ = 0;
};

Pose3 gtAt(const Trajectory& gt, double t) {
  const StampedPose* best = &gt.front();
  for (const auto& s : gt)
    if (std::abs(s.t - t) < std::abs(best->t - t)) best = &s;
  return best->pose;
}

TEST(PipelineLidar, SweepsBecomeBodyFrameOdometry) {
  sim::ScenarioOptions so =
      sim::loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml");
  so.duration = 4.0;
  so.camera.enabled = false;
  so.wheel.enabled = false;
  so.faults.clear();
  sim::Simulator simulator(so);
  Pipeline p(lidarDeadReckoning());
  EXPECT_EQ(p.setLidarOdometry(std::make_unique<l::LidarOdometry>(simLidarOptions(so.lidar)),
                               simulator.rig().T_base_lidar),
            "");
  ASSERT_TRUE(p.hasLidarOdometry());
  // setLidarOdometry rotates the body-frame gyro into the LiDAR frame for deskew.
  EXPECT_LT((p.lidarOdometry()->options().R_lidar_imu -
             simulator.rig().T_base_lidar.linear().transpose()).norm(), 1e-12);
  Sink sink(p, simulator.rig().T_base_imu);
  simulator.run(sink);
  EXPECT_EQ(p.lidarSweeps(), 40 + 2);
  EXPECT_EQ(p.lidarValid(), 39);  // all but the first (map) and the two bad ones
  EXPECT_EQ(p.lidarDrops().size(), 3u);  // first sweep, duplicate stamp, all NaN
  EXPECT_EQ(p.latencies().size(), 39u);
  for (const auto& lr : p.latencies()) {
    EXPECT_EQ(lr.sensor_id, "lidar");
    EXPECT_GT(lr.milliseconds, 0.0);
    EXPECT_TRUE(lr.accepted);
  }
  // The composed trajectory: relative body motion from the first to the last pose.
  const Trajectory& tr = p.trajectory();
  ASSERT_GE(tr.size(), 38u);
  const Pose3 est = tr.front().pose.inverse() * tr.back().pose;
  const Pose3 truth = gtAt(sink.gt, tr.front().t).inverse() * gtAt(sink.gt, tr.back().t);
  const double dist = truth.translation().norm();
  const double err = (est.translation() - truth.translation()).norm();
  const double rot = Eigen::AngleAxisd(est.linear().transpose() * truth.linear()).angle();
  std::printf("pipeline lidar: %.2f m travelled, end error %.3f m, %.3f deg\n", dist, err,
              rot * 180.0 / M_PI);
  EXPECT_GT(dist, 1.0);
  EXPECT_LT(err, 0.03 * dist + 0.02);
  EXPECT_LT(rot, 0.5 * M_PI / 180.0);
}

// Bag playback installs the front-end at the first sweep (when the extrinsic is known): the
// IMU received before must already be buffered, or that sweep is mapped without deskew.
TEST(PipelineLidar, ImuBeforeTheFrontEndIsBufferedForTheFirstSweep) {
  Pipeline p(lidarDeadReckoning());
  // What a default front-end bridges a dropout with (max_bridged_gap + max_time_gap, 11 s).
  const double keep = l::lidarImuBufferSeconds(l::LidarOdometryOptions());
  const int n = static_cast<int>(std::lround(200.0 * (keep + 1.5)));
  for (int i = 0; i <= n; ++i) {  // 1.5 s more than that at 200 Hz, no front-end yet
    ImuSample s;
    s.t = 0.005 * i;
    s.gyro = Vec3(0.0, 0.0, 0.5);
    s.accel = Vec3(0.0, 0.0, 9.81);
    p.addImu(s);
  }
  // The last `keep` seconds are kept (bounded), not everything and not nothing.
  EXPECT_GE(p.lidarImuBuffered(), static_cast<std::size_t>(200.0 * keep) - 1);
  EXPECT_LE(p.lidarImuBuffered(), static_cast<std::size_t>(200.0 * keep) + 3);
  const std::size_t before = p.lidarImuBuffered();
  sim::ScenarioOptions so =
      sim::loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml");
  ASSERT_EQ(p.setLidarOdometry(std::make_unique<l::LidarOdometry>(simLidarOptions(so.lidar))), "");
  EXPECT_EQ(p.lidarImuBuffered(), before) << "installing the front-end keeps the buffer";
  ImuSample nan;
  nan.t = 0.005 * (n + 1);
  nan.gyro = Vec3(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  p.addImu(nan);
  EXPECT_EQ(p.lidarImuBuffered(), before) << "a non-finite gyro is not buffered";
}

TEST(PipelineLidar, WithoutFrontEndSweepsAreDropped) {
  Pipeline p(lidarDeadReckoning());
  l::LidarSweep s;
  s.stamp = 1.0;
  const l::LidarResult r = p.addLidarSweep(s);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(p.lidarSweeps(), 1);
  EXPECT_EQ(p.lidarValid(), 0);
  EXPECT_EQ(p.lidarDrops().count("no lidar front-end configured"), 1u);
  EXPECT_TRUE(p.trajectory().empty());
  // Invalid options are refused and nothing is installed.
  l::LidarOdometryOptions bad;
  bad.preprocess.num_rings = 0;
  EXPECT_NE(p.setLidarOdometry(std::make_unique<l::LidarOdometry>(bad)), "");
  EXPECT_FALSE(p.hasLidarOdometry());
}

}  // namespace
