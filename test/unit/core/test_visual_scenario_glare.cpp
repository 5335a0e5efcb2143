// The glare fault of scenarios/indoor_hall_faults.yaml (strength 0.8, 15-17 s) seen by the
// visual front-end: every frame inside the window carries the glare flag (saturated share past
// kMaxSaturatedShare), no frame in the second before or after it does, and the figures the
// fusion receives (entropy, illumination) move. Also: the clean frames of the three
// scenarios stay far below the threshold (no false glare).
#include "dynamic_fusion_slam/core/pipeline/sim_visual.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "dynamic_fusion_slam/core/visual/image_quality.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;
namespace v = dynamic_fusion_slam::core::visual;

namespace {

struct Frame {
  double t = 0.0;
  v::ImageQuality iq;
  QualityFigures q;
};

/// Runs the front-end on the stereo frames with stamps in [from, to) (earlier ones are
/// rendered, with their faults, but not processed).
class GlareSink : public SimSink {
 public:
  GlareSink(v::VisualOdometry& vo, double from) : vo_(vo), from_(from) {}
  void onStereo(const StereoFrame& f) override {
    if (f.stamp < from_) return;
    const v::VisualOdometryResult r = vo_.processStereo(f.stamp, f.left, f.right);
    frames.push_back({f.stamp, r.image_quality, r.measurement.quality});
  }
  std::vector<Frame> frames;

 private:
  v::VisualOdometry& vo_;
  double from_;
};

const FaultSpec* glareFault(const ScenarioOptions& s) {
  for (const FaultSpec& f : s.faults)
    if (f.kind == FaultKind::Glare && f.sensor == "camera") return &f;
  return nullptr;
}

}  // namespace

TEST(VisualScenarioGlare, IndoorHallFaultsGlareWindowIsFlagged) {
  ScenarioOptions s = loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall_faults.yaml");
  const FaultSpec* g = glareFault(s);
  ASSERT_NE(g, nullptr) << "indoor_hall_faults.yaml has no camera glare fault";
  const double a = g->start, b = g->end;
  std::printf("glare fault: %.1f-%.1f s, strength %.2f\n", a, b, g->magnitude);
  // Half resolution keeps the test fast (the glare's geometry scales with the image, so the
  // saturated share is that of the 640x480 view, checked at 640x480 to be >= 0.27 too); only
  // the stream up to one second after the glare.
  s.duration = b + 1.2;
  s.camera.width = 320;
  s.camera.height = 240;
  s.camera.fx = s.camera.fy = 200.0;
  s.lidar.enabled = false;
  s.wheel.enabled = false;
  ASSERT_EQ(s.validate(), "");
  Simulator sim(s);
  std::string why;
  auto vo = makeSimVisualOdometry(sim.rig(), false, v::VisualOdometryOptions(), &why);
  ASSERT_TRUE(vo) << why;
  GlareSink sink(*vo, a - 1.2);
  sim.run(sink);

  int during = 0, before = 0, after = 0;
  double entropy_before = 0.0, entropy_during = 0.0, mean_before = 0.0, mean_during = 0.0;
  double min_share = 1.0;
  for (const Frame& f : sink.frames) {
    if (f.t >= a - 1.0 && f.t < a) {
      ++before;
      EXPECT_FALSE(f.iq.glare()) << "glare flag before the fault at t=" << f.t << " (share "
                                 << f.iq.saturated_share << ")";
      entropy_before += f.iq.entropy_bits;
      mean_before += f.iq.mean;
    } else if (f.t >= a && f.t < b) {
      ++during;
      EXPECT_TRUE(f.iq.glare()) << "glare not flagged at t=" << f.t << " (saturated share "
                                << f.iq.saturated_share << ", threshold " << v::kMaxSaturatedShare << ")";
      EXPECT_GT(f.iq.saturated_share, v::kMaxSaturatedShare);
      min_share = std::min(min_share, f.iq.saturated_share);
      entropy_during += f.iq.entropy_bits;
      mean_during += f.iq.mean;
      // What the fusion receives: the image figures are filled on every frame.
      EXPECT_GE(f.q.entropy, 0.0);
      EXPECT_GE(f.q.illumination_mean, 0.0);
    } else if (f.t >= b + 0.1 && f.t < b + 1.0) {
      ++after;
      EXPECT_FALSE(f.iq.glare()) << "glare flag after the fault at t=" << f.t;
    }
  }
  ASSERT_GE(during, 35);  // 2 s at 20 Hz
  ASSERT_GE(before, 15);
  ASSERT_GE(after, 15);
  entropy_before /= before;
  entropy_during /= during;
  mean_before /= before;
  mean_during /= during;
  std::printf("before: entropy %.2f bits, mean %.1f; glare: entropy %.2f bits, mean %.1f, saturated share "
              ">= %.3f (threshold %.2f)\n",
              entropy_before, mean_before, entropy_during, mean_during, min_share, v::kMaxSaturatedShare);
  // The veil and the flare brighten the image clearly and flatten its histogram.
  EXPECT_GT(mean_during, mean_before + 40.0);
  EXPECT_LT(entropy_during, entropy_before);
}

TEST(VisualScenarioGlare, CleanFramesOfEveryScenarioAreFarBelowTheThreshold) {
  for (const char* name : {"indoor_hall", "outdoor_park", "corridor"}) {
    ScenarioOptions s = loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
    s.world.moving_objects = 0;
    Simulator sim(s);
    v::ImageQualityAnalyzer analyzer;
    double worst = 0.0;
    for (double t = 0.0; t < s.duration; t += 4.0) {
      const StereoFrame f = sim.stereoFrame(t);
      const v::ImageQuality q = analyzer.analyze(f.left);
      worst = std::max(worst, q.saturated_share);
      EXPECT_FALSE(q.glare()) << name << " t=" << t << " share " << q.saturated_share;
    }
    std::printf("%s: clean saturated share <= %.4f\n", name, worst);
    EXPECT_LT(worst, 0.5 * v::kMaxSaturatedShare) << name;
  }
}
