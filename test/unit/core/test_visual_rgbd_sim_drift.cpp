// RGB-D vs stereo visual odometry on the simulated indoor_hall (issue 4: RGB-D drifts more):
// the composed relative motions over 4 s against the ground truth, RGB-D with and without the
// simulator's depth noise, which separates the depth noise from the rest of the chain.
#include "dynamic_fusion_slam/core/pipeline/sim_visual.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;
namespace v = dynamic_fusion_slam::core::visual;

namespace {

/// Composes the valid relative measurements; keeps the ground truth.
class DriftSink : public SimSink {
 public:
  explicit DriftSink(v::VisualOdometry& vo) : vo_(vo) {}
  void onStereo(const StereoFrame& f) override { add(vo_.processStereo(f.stamp, f.left, f.right)); }
  void onRgbd(const RgbdFrame& f) override { add(vo_.processRgbd(f.stamp, f.image, f.depth)); }
  void onGroundTruth(const NavState& s) override { gt[s.t] = s.pose; }
  Pose3 truthAt(double t) const {
    auto it = gt.lower_bound(t - 1e-6);
    return it == gt.end() ? gt.rbegin()->second : it->second;
  }
  Pose3 est = Pose3::Identity();
  double first = -1.0, last = -1.0;
  int frames = 0, valid = 0, keyframes = 0;
  double landmarks = 0.0, depth = 0.0;   ///< sums over the keyframes
  std::map<std::string, int> reasons;    ///< keyframe reasons
  std::map<double, Pose3> gt;

 private:
  void add(const v::VisualOdometryResult& r) {
    ++frames;
    keyframes += r.keyframe ? 1 : 0;
    if (r.keyframe) {
      ++reasons[r.keyframe_reason];
      landmarks += r.landmark_count;
      depth += r.median_depth_m;
    }
    if (!r.measurement.valid) return;
    if (first < 0.0) first = r.measurement.t_start;
    // Gaps would lose motion: the check below needs every frame to be registered.
    if (last >= 0.0 && std::abs(r.measurement.t_start - last) > 1e-6) ++gaps;
    last = r.measurement.t_end;
    est = est * r.measurement.pose;
    ++valid;
  }
  v::VisualOdometry& vo_;

 public:
  int gaps = 0;
};

struct Drift {
  double dist = 0.0, error = 0.0;
  int frames = 0, valid = 0, keyframes = 0, gaps = 0;
};

Drift run(CameraMode mode, double depth_noise, int width, double depth_max = 10.0) {
  ScenarioOptions s = loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml");
  s.duration = 4.0;
  s.camera.mode = mode;
  s.camera.width = width;
  s.camera.height = width * 3 / 4;
  s.camera.fx = s.camera.fy = 400.0 * width / 640.0;
  s.camera.depth_noise = depth_noise;
  s.camera.depth_max = depth_max;
  s.lidar.enabled = false;
  s.wheel.enabled = false;
  s.faults.clear();
  Simulator sim(s);
  std::string why;

  auto vo = makeSimVisualOdometry(sim.rig(), mode == CameraMode::Rgbd, v::VisualOdometryOptions(), &why, 0.3, std::max(10.0, depth_max));
  EXPECT_TRUE(vo) << why;
  Drift d;
  if (!vo) return d;
  DriftSink sink(*vo);
  sim.run(sink);
  if (sink.first < 0.0) return d;
  const Pose3 truth = sink.truthAt(sink.first).inverse() * sink.truthAt(sink.last);
  d.dist = truth.translation().norm();
  d.error = (sink.est.translation() - truth.translation()).norm();
  d.frames = sink.frames;
  d.valid = sink.valid;
  d.keyframes = sink.keyframes;
  d.gaps = sink.gaps;
  std::printf("%s %dpx depth_noise %.4f depth_max %.0f m: %d frames, %d valid, %d keyframes, %d gaps; %.2f m driven, "
              "error %.3f m (%.1f %%)\n",
              mode == CameraMode::Rgbd ? "rgbd" : "stereo", width, depth_noise, depth_max, d.frames, d.valid,
              d.keyframes, d.gaps, d.dist, d.error, 100.0 * d.error / std::max(1e-9, d.dist));
  std::printf("  keyframes: mean %.0f landmarks, median depth %.2f m; reasons:",
              sink.landmarks / std::max(1, sink.keyframes), sink.depth / std::max(1, sink.keyframes));
  for (const auto& kv : sink.reasons) std::printf(" [%s] %d", kv.first.c_str(), kv.second);
  std::printf("\n");
  return d;
}

}  // namespace

// Measured (4 s of indoor_hall at 320x240, fx 200): stereo 3.2 %; RGB-D 5.7 % with exact
// depth and 6.4 % with the simulator's depth noise (sigma = 0.0015 Z^2): the depth noise adds
// little; RGB-D takes ~2.3x as many keyframes as stereo (16 vs 7), each a chained error,
// renewed for "tracked share" (14 of 16). The reason is the depth range: the simulated sensor
// gives depth to 10 m (scenario camera.depth_max), so RGB-D keyframes hold 87 landmarks with a
// median depth of 2.5 m against stereo's 133 at 9.1 m; near landmarks leave the view sooner.
// With depth to 30 m (exact): 8 keyframes, 148 landmarks at 8.5 m, 3.7 %. (Accepting depths
// across edges, max_depth_spread 0.2 or 1.0, makes it worse: 8.6 / 8.0 %.)
TEST(VisualRgbdSimDrift, RgbdDriftIsNotMadeByTheDepthNoise) {
  const Drift stereo = run(CameraMode::Stereo, 0.0, 320);
  const Drift clean = run(CameraMode::Rgbd, 0.0, 320);
  const Drift noisy = run(CameraMode::Rgbd, 0.0015, 320);
  const Drift far = run(CameraMode::Rgbd, 0.0, 320, 30.0);
  for (const Drift* d : {&stereo, &clean, &noisy}) {
    EXPECT_GT(d->dist, 2.5);
    EXPECT_GE(d->valid, d->frames - 3);
    EXPECT_EQ(d->gaps, 0);
  }
  EXPECT_LT(stereo.error, 0.05 * stereo.dist);
  EXPECT_LT(clean.error, 0.08 * clean.dist);
  EXPECT_LT(noisy.error, 0.08 * noisy.dist);
  // The noise costs at most 2 % of the distance on top of the noiseless chain.
  EXPECT_LT(noisy.error - clean.error, 0.02 * noisy.dist);
  // RGB-D renews its keyframe much more often than stereo.
  EXPECT_GT(clean.keyframes, stereo.keyframes);
  // ... because the sensor's depth ends at 10 m: with depth to 30 m it keeps as many keyframes
  // and nearly the accuracy of stereo.
  EXPECT_GE(far.valid, far.frames - 3);
  EXPECT_LT(far.keyframes, clean.keyframes);
  EXPECT_LT(far.error, clean.error);
}
