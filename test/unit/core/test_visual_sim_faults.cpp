// The visual front-end on the simulator's stereo stream with camera faults: darkness, glare,
// blur and frozen frames must each push their quality figure past the threshold the fusion
// uses (image_quality.h) while the fault is active, and bring it back after it; the
// front-end must produce valid measurements again after each fault.
#include "dynamic_fusion_slam/core/pipeline/sim_visual.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "dynamic_fusion_slam/core/visual/image_quality.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;
namespace v = dynamic_fusion_slam::core::visual;

namespace {

FaultSpec fault(FaultKind k, double a, double b, double m = 0.0) {
  FaultSpec f;
  f.kind = k;
  f.sensor = "camera";
  f.start = a;
  f.end = b;
  f.magnitude = m;
  return f;
}

struct Frame {
  double t = 0.0;
  v::ImageQuality iq;
  QualityFigures q;  ///< as the fusion receives it
  bool valid = false;
  std::string reason;
};

/// Runs the front-end on every stereo frame the simulator streams.
class VisualSink : public SimSink {
 public:
  explicit VisualSink(v::VisualOdometry& vo) : vo_(vo) {}
  void onStereo(const StereoFrame& f) override {
    const v::VisualOdometryResult r = vo_.processStereo(f.stamp, f.left, f.right);
    frames.push_back({f.stamp, r.image_quality, r.measurement.quality, r.measurement.valid,
                      r.reason});
  }
  std::vector<Frame> frames;

 private:
  v::VisualOdometry& vo_;
};

/// The fault stream: 7 s of indoor_hall at half resolution, one camera fault after another.
std::vector<Frame> runFaultStream() {
  ScenarioOptions s = loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml");
  s.duration = 7.0;
  s.camera.width = 320;  // half resolution keeps the test fast
  s.camera.height = 240;
  s.camera.fx = s.camera.fy = 200.0;
  s.lidar.enabled = false;
  s.wheel.enabled = false;
  s.faults = {fault(FaultKind::Darkness, 1.0, 1.6, 0.12), fault(FaultKind::Glare, 2.4, 3.0, 1.0),
              fault(FaultKind::Blur, 3.8, 4.4, 3.0), fault(FaultKind::Frozen, 5.2, 5.8)};
  EXPECT_EQ(s.validate(), "");
  Simulator sim(s);
  std::string why;
  auto vo = makeSimVisualOdometry(sim.rig(), false, v::VisualOdometryOptions(), &why);
  EXPECT_TRUE(vo) << why;
  if (!vo) return {};
  VisualSink sink(*vo);
  sim.run(sink);
  return sink.frames;
}

/// Frames with t in [a, b).
std::vector<Frame> window(const std::vector<Frame>& frames, double a, double b) {
  std::vector<Frame> out;
  for (const Frame& f : frames)
    if (f.t >= a - 1e-9 && f.t < b - 1e-9) out.push_back(f);
  return out;
}

/// Every frame inside the fault [a, b) passes `degraded`; no frame in the 0.6 s before the
/// fault nor from 0.1 s after its end for 0.6 s does; a valid measurement follows the fault
/// within 0.5 s.
void check(const std::vector<Frame>& frames, const char* name, double a, double b,
           const std::function<bool(const Frame&)>& degraded) {
  SCOPED_TRACE(name);
  const auto during = window(frames, a, b);
  ASSERT_GE(during.size(), 10u);
  for (const Frame& f : during)
    EXPECT_TRUE(degraded(f)) << "not seen at t=" << f.t << " (mean " << f.iq.mean << ", saturated "
                             << f.iq.saturated_share << ", blur " << f.iq.blur << ", entropy "
                             << f.iq.entropy_bits << ")";
  const auto before = window(frames, a - 0.6, a);
  const auto after = window(frames, b + 0.1, b + 0.7);
  ASSERT_GE(before.size(), 8u);
  ASSERT_GE(after.size(), 8u);
  for (const Frame& f : before) EXPECT_FALSE(degraded(f)) << "before the fault, t=" << f.t;
  for (const Frame& f : after) EXPECT_FALSE(degraded(f)) << "after the fault, t=" << f.t;
  bool recovered = false;
  for (const Frame& f : window(frames, b, b + 0.5)) recovered = recovered || f.valid;
  EXPECT_TRUE(recovered) << "no valid measurement within 0.5 s after the fault";
}

TEST(VisualSimFaults, EachFaultMovesItsFigurePastTheThresholdAndBack) {
  const std::vector<Frame> frames = runFaultStream();
  ASSERT_GE(frames.size(), 130u);

  // Clean start: the front-end tracks and the figures are on the good side.
  const auto clean = window(frames, 0.2, 1.0);
  int valid = 0;
  for (const Frame& f : clean) {
    valid += f.valid ? 1 : 0;
    EXPECT_GT(f.q.entropy, v::kMinEntropyBits) << f.t;
    EXPECT_GT(f.q.coverage, v::kMinFeatureCoverage) << f.t;
    EXPECT_GT(f.q.feature_count, 50) << f.t;
  }
  EXPECT_GE(valid, static_cast<int>(clean.size()) - 1);

  check(frames, "darkness", 1.0, 1.6, [](const Frame& f) {
    return f.q.illumination_mean < v::kMinIlluminationMean && f.iq.dark();
  });
  // The entry into darkness is an illumination jump the fusion sees.
  const auto entry = window(frames, 1.0, 1.05);
  ASSERT_EQ(entry.size(), 1u);
  EXPECT_LT(entry[0].q.illumination_change, -v::kMaxIlluminationChange);

  check(frames, "glare", 2.4, 3.0, [](const Frame& f) {
    return f.q.saturated_share > v::kMaxSaturatedShare && f.iq.glare();
  });

  check(frames, "blur", 3.8, 4.4, [](const Frame& f) {
    return f.q.blur < v::kMinBlurVariance && f.iq.blurred();
  });

  // Frozen: the first frozen frame repeats the last one before the fault, so every frame in
  // the window is flagged, and dropped.
  check(frames, "frozen", 5.2, 5.8, [](const Frame& f) { return f.q.frozen && f.iq.frozen; });
  for (const Frame& f : window(frames, 5.2, 5.8)) {
    EXPECT_FALSE(f.valid) << f.t;
    EXPECT_NE(f.reason.find("frozen"), std::string::npos) << f.reason;
  }
  // The dropout counter reports the frozen frames on the first valid measurement after them.
  for (const Frame& f : window(frames, 5.8, 6.4)) {
    if (!f.valid) continue;
    EXPECT_GE(f.q.dropout_count, 10) << f.t;
    break;
  }
}

}  // namespace
