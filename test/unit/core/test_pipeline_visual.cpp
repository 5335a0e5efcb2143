// The pipeline's owned visual front-end: frames through addStereo / addRgbd reach the
// estimator (stereo-only dead reckoning composes them), latencies are recorded, bad frames are
// counted per reason and never break the state; the simulator camera model (sim_visual) gives
// the same calibration `simulate` writes into camera_info.
#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"
#include "dynamic_fusion_slam/core/pipeline/pipeline.h"
#include "dynamic_fusion_slam/core/pipeline/sim_visual.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace dynamic_fusion_slam::core;
namespace v = dynamic_fusion_slam::core::visual;

namespace {

std::unique_ptr<Estimator> stereoDeadReckoning(const std::string& sensor = "stereo") {
  EstimatorOptions o;
  o.dead_reckoning.source = DeadReckoningOptions::Source::Odometry;
  o.dead_reckoning.odometry_sensor = sensor;
  return makeEstimator(o);
}

sim::ScenarioOptions smallScenario(bool rgbd) {
  sim::ScenarioOptions s = sim::loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml");
  s.duration = 3.0;
  s.camera.width = 320;
  s.camera.height = 240;
  s.camera.fx = s.camera.fy = 200.0;
  s.camera.mode = rgbd ? sim::CameraMode::Rgbd : sim::CameraMode::Stereo;
  s.lidar.enabled = false;
  s.wheel.enabled = false;
  s.faults.clear();
  return s;
}

/// Simulator camera frames into the pipeline; keeps the ground truth.
class Sink : public sim::SimSink {
 public:
  explicit Sink(Pipeline& p) : p_(p) {}
  void onStereo(const sim::StereoFrame& f) override { p_.addStereo(f.stamp, f.left, f.right); }
  void onRgbd(const sim::RgbdFrame& f) override { p_.addRgbd(f.stamp, f.image, f.depth); }
  void onGroundTruth(const NavState& s) override { gt.push_back({s.t, s.pose}); }
  Trajectory gt;

 private:
  Pipeline& p_;
};

Pose3 gtAt(const Trajectory& gt, double t) {
  const StampedPose* best = &gt.front();
  for (const auto& s : gt)
    if (std::abs(s.t - t) < std::abs(best->t - t)) best = &s;
  return best->pose;
}

void runAndCheck(bool rgbd) {
  const sim::ScenarioOptions so = smallScenario(rgbd);
  sim::Simulator sim(so);
  Pipeline p(stereoDeadReckoning(rgbd ? "rgbd" : "stereo"));
  std::string why;
  auto vo = makeSimVisualOdometry(sim.rig(), rgbd, v::VisualOdometryOptions(), &why);
  ASSERT_TRUE(vo) << why;
  p.setVisualOdometry(std::move(vo));
  ASSERT_TRUE(p.hasVisualOdometry());
  Sink sink(p);
  sim.run(sink);
  EXPECT_EQ(p.visualFrames(), 61);  // 3 s at 20 Hz, both ends
  EXPECT_GE(p.visualValid(), 55);
  std::printf("%s: %ld frames, %ld valid\n", rgbd ? "rgbd" : "stereo", p.visualFrames(),
              p.visualValid());
  EXPECT_EQ(p.latencies().size(), static_cast<std::size_t>(p.visualFrames()));
  for (const auto& l : p.latencies()) {
    EXPECT_EQ(l.sensor_id, rgbd ? "rgbd" : "stereo");
    EXPECT_GT(l.milliseconds, 0.0);
  }
  // The composed visual trajectory follows the truth: relative motion over the run.
  ASSERT_GE(p.trajectory().size(), 50u);
  const auto& tr = p.trajectory();
  const Pose3 est = tr.front().pose.inverse() * tr.back().pose;
  const Pose3 truth = gtAt(sink.gt, tr.front().t).inverse() * gtAt(sink.gt, tr.back().t);
  const double dist = truth.translation().norm();
  EXPECT_GT(dist, 2.0);
  // Stereo drifts ~2-3 % here; RGB-D (noisier depth at 320x240, fx 200) ~10 %.
  const double share = rgbd ? 0.15 : 0.05;
  EXPECT_LT((est.translation() - truth.translation()).norm(), share * dist + 0.05)
      << "est " << est.translation().transpose() << " truth " << truth.translation().transpose();
  EXPECT_LT(Eigen::AngleAxisd(est.linear().transpose() * truth.linear()).angle(), 0.05);
}

TEST(PipelineVisual, StereoFramesAreComposedIntoTheTrajectory) { runAndCheck(false); }
TEST(PipelineVisual, RgbdFramesAreComposedIntoTheTrajectory) { runAndCheck(true); }

TEST(PipelineVisual, BadFramesAreCountedAndKeepTheState) {
  Pipeline none(stereoDeadReckoning());
  const cv::Mat img(240, 320, CV_8UC1, cv::Scalar(100));
  const auto r0 = none.addStereo(1.0, img, img);
  EXPECT_FALSE(r0.measurement.valid);
  EXPECT_EQ(none.visualDrops().at("no visual front-end configured"), 1);

  sim::Simulator sim(smallScenario(false));
  Pipeline p(stereoDeadReckoning());
  std::string why;
  p.setVisualOdometry(makeSimVisualOdometry(sim.rig(), false, v::VisualOdometryOptions(), &why));
  ASSERT_TRUE(p.hasVisualOdometry()) << why;
  const sim::StereoFrame a = sim.stereoFrame(0.0), b = sim.stereoFrame(0.05), c = sim.stereoFrame(0.1);
  p.addStereo(0.0, a.left, a.right);
  EXPECT_TRUE(p.addStereo(0.05, b.left, b.right).measurement.valid);
  const std::size_t poses = p.trajectory().size();
  // Out of order, black, mismatched sizes, unsynchronised, NaN stamp: dropped, state kept.
  EXPECT_FALSE(p.addStereo(0.01, c.left, c.right).accepted);
  const cv::Mat black(240, 320, CV_8UC1, cv::Scalar(0));
  EXPECT_FALSE(p.addStereo(0.07, black, black).accepted);
  EXPECT_FALSE(p.addStereo(0.08, c.left, cv::Mat(120, 160, CV_8UC1, cv::Scalar(9))).accepted);
  EXPECT_FALSE(p.addStereo(0.09, 0.2, c.left, c.right).accepted);
  EXPECT_FALSE(p.addStereo(std::nan(""), c.left, c.right).accepted);
  EXPECT_EQ(p.trajectory().size(), poses);
  EXPECT_TRUE(p.trajectory().back().pose.matrix().allFinite());
  EXPECT_TRUE(p.addStereo(0.1, c.left, c.right).measurement.valid);
  EXPECT_EQ(p.trajectory().size(), poses + 1);
  EXPECT_EQ(p.visualFrames(), 8);
  EXPECT_EQ(p.visualValid(), 2);
  EXPECT_GE(p.visualDrops().size(), 4u);
}

TEST(SimVisual, CalibrationMatchesTheSimulatorCamera) {
  sim::CameraIntrinsics K;
  K.fx = 410;
  K.fy = 405;
  K.cx = 320.5;
  K.cy = 240.5;
  K.baseline = 0.1;
  const v::CameraCalibration l = simCalibration(K, false), r = simCalibration(K, true);
  EXPECT_EQ(l.validate(), "");
  EXPECT_TRUE(l.isRectified());
  EXPECT_DOUBLE_EQ(l.K[0], 410);
  EXPECT_DOUBLE_EQ(l.K[5], 240.5);
  EXPECT_DOUBLE_EQ(l.P[3], 0.0);
  EXPECT_DOUBLE_EQ(r.P[3], -41.0);
  v::StereoRig rig;
  std::string why;
  ASSERT_TRUE(rig.configure(l, r, &why)) << why;
  EXPECT_NEAR(rig.baseline(), 0.1, 1e-12);
  sim::SensorRig bad;
  bad.camera.fx = 0.0;
  EXPECT_EQ(makeSimVisualOdometry(bad, false, v::VisualOdometryOptions(), &why), nullptr);
  EXPECT_FALSE(why.empty());
}

}  // namespace
