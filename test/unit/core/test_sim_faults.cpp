// Fault injection: schedule semantics, and each fault's effect on the simulated stream.
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;

namespace {

ScenarioOptions small(std::vector<FaultSpec> faults, double duration = 4.0) {
  ScenarioOptions s = loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml");
  s.duration = duration;
  s.camera.width = 160;
  s.camera.height = 120;
  s.camera.fx = s.camera.fy = 100.0;
  s.lidar.columns = 360;
  s.faults = std::move(faults);
  return s;
}

FaultSpec fault(FaultKind k, const std::string& sensor, double a, double b, double m = 0.0) {
  FaultSpec f;
  f.kind = k;
  f.sensor = sensor;
  f.start = a;
  f.end = b;
  f.magnitude = m;
  return f;
}

struct Sink : SimSink {
  std::vector<ImuSample> imu;
  std::vector<LidarScan> lidar;
  std::vector<StereoFrame> stereo;
  std::vector<WheelOdom> wheel;
  void onImu(const ImuSample& m) override { imu.push_back(m); }
  void onLidar(const LidarScan& s) override { lidar.push_back(s); }
  void onStereo(const StereoFrame& f) override {
    stereo.push_back(StereoFrame{f.stamp, f.left.clone(), f.right.clone(), cv::Mat()});
  }
  void onWheelOdom(const WheelOdom& w) override { wheel.push_back(w); }
};

Sink run(const ScenarioOptions& s) {
  Sink k;
  Simulator sim(s);
  sim.run(k);
  return k;
}

double meanOf(const std::vector<StereoFrame>& f, double a, double b, bool inside) {
  double sum = 0;
  int n = 0;
  for (const StereoFrame& x : f)
    if ((x.stamp >= a && x.stamp < b) == inside) {
      sum += cv::mean(x.left)[0];
      ++n;
    }
  return n > 0 ? sum / n : -1.0;
}

}  // namespace

TEST(SimFaults, ScheduleWindowsAreHalfOpenAndPerSensor) {
  FaultSchedule s({fault(FaultKind::Dropout, "lidar", 1.0, 2.0), fault(FaultKind::Fog, "lidar", 1.5, 3.0, 5.0)});
  EXPECT_FALSE(s.isActive(FaultKind::Dropout, "lidar", 0.999));
  EXPECT_TRUE(s.isActive(FaultKind::Dropout, "lidar", 1.0));
  EXPECT_TRUE(s.isActive(FaultKind::Dropout, "lidar", 1.999));
  EXPECT_FALSE(s.isActive(FaultKind::Dropout, "lidar", 2.0));
  EXPECT_FALSE(s.isActive(FaultKind::Dropout, "camera", 1.5));
  EXPECT_FALSE(s.isActive(FaultKind::Darkness, "lidar", 1.5));
  ASSERT_NE(s.active(FaultKind::Fog, "lidar", 2.5), nullptr);
  EXPECT_DOUBLE_EQ(s.active(FaultKind::Fog, "lidar", 2.5)->magnitude, 5.0);
  EXPECT_FALSE(s.isActive(FaultKind::Dropout, "lidar", std::nan("")));
  EXPECT_FALSE(FaultSchedule().isActive(FaultKind::Dropout, "imu", 1.0));
}

TEST(SimFaults, DropoutWindowHasNoMessagesOfThatSensorOnly) {
  const Sink k = run(small({fault(FaultKind::Dropout, "lidar", 1.0, 2.0), fault(FaultKind::Dropout, "camera", 2.5, 3.0),
                            fault(FaultKind::Dropout, "imu", 0.5, 0.75), fault(FaultKind::Dropout, "wheel", 3.0, 3.5)}));
  for (const LidarScan& s : k.lidar) EXPECT_FALSE(s.stamp >= 1.0 && s.stamp < 2.0) << s.stamp;
  for (const StereoFrame& f : k.stereo) EXPECT_FALSE(f.stamp >= 2.5 && f.stamp < 3.0) << f.stamp;
  for (const ImuSample& m : k.imu) EXPECT_FALSE(m.t >= 0.5 && m.t < 0.75) << m.t;
  for (const WheelOdom& w : k.wheel) EXPECT_FALSE(w.stamp >= 3.0 && w.stamp < 3.5) << w.stamp;
  EXPECT_EQ(k.lidar.size(), 40u - 10u);
  EXPECT_EQ(k.stereo.size(), 81u - 10u);
  EXPECT_EQ(k.imu.size(), 801u - 50u);
  EXPECT_EQ(k.wheel.size(), 201u - 25u);
}

TEST(SimFaults, DarknessLowersMeanIntensityGlareRaisesIt) {
  const Sink k = run(small({fault(FaultKind::Darkness, "camera", 1.0, 2.0, 0.15), fault(FaultKind::Glare, "camera", 3.0, 3.5, 0.8)}));
  const double dark = meanOf(k.stereo, 1.0, 2.0, true);
  const double normal = meanOf(k.stereo, 0.0, 1.0, true);
  const double glare = meanOf(k.stereo, 3.0, 3.5, true);
  EXPECT_LT(dark, 0.3 * normal);
  EXPECT_GT(glare, normal + 40.0);
}

TEST(SimFaults, FrozenFramesAreIdenticalWithNewStamps) {
  const Sink k = run(small({fault(FaultKind::Frozen, "camera", 1.0, 2.0), fault(FaultKind::Frozen, "lidar", 2.0, 3.0)}));
  const StereoFrame* before = nullptr;
  int frozen = 0;
  for (const StereoFrame& f : k.stereo) {
    if (f.stamp < 1.0) before = &f;
    if (f.stamp >= 1.0 && f.stamp < 2.0) {
      ASSERT_NE(before, nullptr);
      EXPECT_EQ(cv::norm(f.left, before->left, cv::NORM_INF), 0.0);
      EXPECT_EQ(cv::norm(f.right, before->right, cv::NORM_INF), 0.0);
      EXPECT_GT(f.stamp, before->stamp);
      ++frozen;
    }
  }
  EXPECT_EQ(frozen, 20);
  // After the window the images move again.
  EXPECT_GT(cv::norm(k.stereo.back().left, before->left, cv::NORM_L1), 0.0);
  const LidarScan* last = nullptr;
  for (const LidarScan& s : k.lidar) {
    if (s.stamp < 2.0) last = &s;
    if (s.stamp >= 2.0 && s.stamp < 3.0) {
      ASSERT_EQ(s.points.size(), last->points.size());
      for (std::size_t i = 0; i < s.points.size(); i += 50) EXPECT_EQ(s.points[i].x, last->points[i].x);
    }
  }
}

TEST(SimFaults, FogCutsLidarRanges) {
  const Sink k = run(small({fault(FaultKind::Fog, "lidar", 1.0, 2.0, 4.0)}));
  double max_fog = 0, max_clear = 0;
  for (const LidarScan& s : k.lidar)
    for (const LidarPoint& p : s.points) {
      const double r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      double& m = (s.stamp >= 1.0 && s.stamp < 2.0) ? max_fog : max_clear;
      m = std::max(m, r);
    }
  EXPECT_LE(max_fog, 4.0 + 1e-3);
  EXPECT_GT(max_clear, 8.0);
}

TEST(SimFaults, ImuNoiseBurstAndBiasJump) {
  ScenarioOptions s = small({fault(FaultKind::NoiseBurst, "imu", 1.0, 2.0, 20.0), fault(FaultKind::BiasJump, "imu", 3.0, 4.0, 0.5)});
  s.imu.accel_bias_walk = 0.0;
  s.imu.gyro_bias_walk = 0.0;
  Sink k;
  Simulator sim(s);
  sim.run(k);
  double e_in = 0, e_out = 0, jump = 0;
  int n_in = 0, n_out = 0, n_jump = 0;
  for (const ImuSample& m : k.imu) {
    TrajectoryState st = sim.trajectory().state(m.t);
    const ImuSample ideal = ImuSimulator::ideal(st, sim.rig().T_base_imu);
    const Vec3 e = m.accel - ideal.accel - s.imu.initial_accel_bias;
    if (m.t >= 1.0 && m.t < 2.0) { e_in += e.squaredNorm(); ++n_in; }
    else if (m.t < 3.0) { e_out += e.squaredNorm(); ++n_out; }
    else { jump += e.x(); ++n_jump; }
  }
  EXPECT_GT(std::sqrt(e_in / n_in), 10.0 * std::sqrt(e_out / n_out));
  EXPECT_NEAR(jump / n_jump, 0.5, 0.1);
}

TEST(SimFaults, TimeOffsetShiftsStampsAndCrowdAddsMovers) {
  ScenarioOptions s = small({fault(FaultKind::TimeOffset, "camera", 1.0, 2.0, 0.03), fault(FaultKind::Crowd, "world", 2.0, 3.0, 12)});
  Sink k;
  Simulator sim(s);
  sim.run(k);
  int shifted = 0;
  for (const StereoFrame& f : k.stereo) {
    const double frac = f.stamp * 20.0 - std::round(f.stamp * 20.0);
    if (std::abs(frac) > 1e-6) {
      ++shifted;
      EXPECT_NEAR(frac * 0.05, 0.03 - 0.05 * std::round(0.03 / 0.05), 1e-9);
    }
  }
  EXPECT_EQ(shifted, 20);
  int active_in = 0, active_out = 0;
  for (const MovingObject& m : sim.world().movingObjects()) {
    active_in += m.active(2.5);
    active_out += m.active(1.0);
  }
  EXPECT_GE(active_in - active_out, 8);
}

TEST(SimFaults, ImageEffectsOnSyntheticImage) {
  cv::Mat img(100, 200, CV_8UC1);
  cv::randu(img, 0, 255);
  cv::Mat occ = img.clone();
  applyOcclusion(occ, 0.3);
  cv::Mat diff = occ != img;
  EXPECT_LE(cv::countNonZero(diff(cv::Rect(60, 0, 140, 100))), 0);
  EXPECT_GT(cv::countNonZero(diff(cv::Rect(0, 0, 60, 100))), 5000);
  cv::Mat blur = img.clone();
  applyBlur(blur, 3.0);
  cv::Mat l0, l1;
  cv::Laplacian(img, l0, CV_64F);
  cv::Laplacian(blur, l1, CV_64F);
  cv::Scalar m0, s0, m1, s1;
  cv::meanStdDev(l0, m0, s0);
  cv::meanStdDev(l1, m1, s1);
  EXPECT_LT(s1[0], 0.1 * s0[0]);
  cv::Mat glare = img.clone();
  applyGlare(glare, 1.0, 100, 50);
  EXPECT_GT(cv::mean(glare)[0], cv::mean(img)[0] + 50);
  // Empty and wrong-type images are ignored.
  cv::Mat empty;
  applyGlare(empty, 1.0, 0, 0);
  applyBlur(empty, 2.0);
  applyOcclusion(empty, 0.5);
  EXPECT_TRUE(empty.empty());
}
