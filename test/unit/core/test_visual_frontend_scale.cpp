// The stereo front-end's forward scale on the simulator with and without the straight-edge
// weights (straight_edge.h; the bias they remove and the measurements: test_visual_stage_bias.cpp):
// the summed valid steps' forward (body x) translation against the truth, and the keyframes.
// DFS_STAGE_SCENARIO / DFS_STAGE_SEED / DFS_STAGE_SECONDS and DFS_STAGE_EDGE_{WEIGHT,T,SIDE_T,CONTRAST,
// ANGLE,LENGTH} override the run for measurements (the assertions hold for the defaults only).
#include "dynamic_fusion_slam/core/pipeline/sim_visual.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "dynamic_fusion_slam/core/visual/visual_odometry.h"
#include "test_stereo_scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;
namespace v = dynamic_fusion_slam::core::visual;

namespace {

std::string envOr(const char* name, const char* fallback) {
  const char* e = std::getenv(name);
  return e != nullptr && *e != '\0' ? e : fallback;
}

/// The real front-end (VisualOdometry) with and without the straight-edge weights on the same
/// frames: forward (body x) scale of the summed valid steps against the truth, keyframes.
class FrontEndSink : public SimSink {
 public:
  explicit FrontEndSink(const Simulator& sim) : sim_(sim) {
    std::string why;
    for (int k = 0; k < 2; ++k) {
      v::VisualOdometryOptions o;
      o.straight_edge.enabled = k == 1;
      if (const char* w = std::getenv("DFS_STAGE_EDGE_WEIGHT")) o.motion.weak_direction_weight = std::atof(w);
      if (const char* t = std::getenv("DFS_STAGE_EDGE_T")) o.straight_edge.min_t = std::atof(t);
      if (const char* t = std::getenv("DFS_STAGE_EDGE_SIDE_T")) o.straight_edge.min_side_t = std::atof(t);
      if (const char* c = std::getenv("DFS_STAGE_EDGE_CONTRAST")) o.straight_edge.min_contrast = std::atof(c);
      if (const char* a = std::getenv("DFS_STAGE_EDGE_ANGLE")) o.straight_edge.max_angle_deg = std::atof(a);
      if (const char* l = std::getenv("DFS_STAGE_EDGE_LENGTH")) o.straight_edge.half_length_px = std::atof(l);
      vo_[k] = makeSimVisualOdometry(sim.rig(), false, o, &why);
    }
  }
  void onStereo(const StereoFrame& f) override {
    for (int k = 0; k < 2; ++k) {
      if (!vo_[k]) continue;
      const v::VisualOdometryResult r = vo_[k]->processStereo(f.stamp, f.left, f.right);
      keyframes[k] += r.keyframe ? 1 : 0;
      if (!r.measurement.valid) continue;
      const Pose3 truth = sim_.trajectory().pose(r.measurement.t_start).inverse() * sim_.trajectory().pose(r.measurement.t_end);
      est_fwd[k] += r.measurement.pose.translation().x();
      true_fwd[k] += truth.translation().x();
      ++steps[k];
    }
  }
  double scalePercent(int k) const { return 100.0 * (est_fwd[k] / true_fwd[k] - 1.0); }
  std::unique_ptr<v::VisualOdometry> vo_[2];
  int keyframes[2] = {0, 0}, steps[2] = {0, 0};
  double est_fwd[2] = {0, 0}, true_fwd[2] = {0, 0};

 private:
  const Simulator& sim_;
};

// The real front-end on corridor (seeds 101, 202, 37; 20 s each): the straight-edge weights
// remove most of the forward scale bias without more keyframes. Single runs scatter by ~0.7 %
// (seeds 5-8 with the same detector: +0.71 / +0.41 / +0.10 / -0.50 %, without +4.26 / +2.97 /
// +1.69 / +1.82 %), hence the mean of three. DFS_STAGE_SEED runs one seed (measurements).
TEST(VisualFrontEndScale, CorridorStraightEdgeWeights) {
  const std::string scenario = envOr("DFS_STAGE_SCENARIO", "corridor");
  const double seconds = std::stod(envOr("DFS_STAGE_SECONDS", "20"));
  std::vector<int> seeds = {101, 202, 37};
  if (std::getenv("DFS_STAGE_SEED") != nullptr) seeds = {std::stoi(envOr("DFS_STAGE_SEED", "101"))};
  double mean[2] = {0.0, 0.0};
  for (const int seed : seeds) {
    ScenarioOptions so = dynamic_fusion_slam::test::stereoOnlyScenario(scenario, seconds);
    so.seed = seed;
    Simulator sim(so);
    FrontEndSink sink(sim);
    ASSERT_TRUE(sink.vo_[0] && sink.vo_[1]);
    sim.run(sink);
    for (int k = 0; k < 2; ++k) {
      std::printf("%s seed %d, %.0f s, VisualOdometry %s: steps %d keyframes %d forward scale %+.3f %%\n", scenario.c_str(),
                  seed, seconds, k == 1 ? "with straight-edge weights" : "without", sink.steps[k], sink.keyframes[k],
                  sink.scalePercent(k));
      mean[k] += sink.scalePercent(k) / seeds.size();
    }
    ASSERT_GT(sink.steps[1], 250);
    EXPECT_GT(sink.scalePercent(0), 1.0) << "seed " << seed;
    EXPECT_LT(sink.scalePercent(1), sink.scalePercent(0) - 1.0) << "seed " << seed;
    EXPECT_LT(sink.keyframes[1], 1.3 * sink.keyframes[0]) << "seed " << seed;
  }
  std::printf("mean forward scale without %+.3f %%, with the weights %+.3f %%\n", mean[0], mean[1]);
  EXPECT_LT(std::abs(mean[1]), 1.0);
  EXPECT_LT(std::abs(mean[1]), 0.4 * mean[0]);
}

}  // namespace
