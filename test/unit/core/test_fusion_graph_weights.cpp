// How SlidingWindowGraph applies the sensors' weights: a weight scales every factor of its
// sensor in the window, and a sensor left out of the weights (one that stopped reporting)
// keeps the weight last applied to its factors instead of losing or regaining them.
#include "dynamic_fusion_slam/core/fusion/sliding_window_graph.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

using namespace dynamic_fusion_slam::core;

namespace {

/// Two nodes (0 and 1 s) without IMU; node 0 held by a tight prior; node 1 seen by an
/// absolute pose of sensor "a" at x = 0 and one of sensor "b" at x = 1 m, equal covariance.
struct TwoSensors {
  SlidingWindowGraph g;
  explicit TwoSensors() : g(options()) {
    Vec15 d = Vec15::Constant(1e-8);
    g.initialise(NavState(), d.asDiagonal());
    EXPECT_NE(g.ensureNode(1.0), nullptr);
    const Mat6 cov = Mat6::Identity() * 1e-4;
    Pose3 b = Pose3::Identity();
    b.translation().x() = 1.0;
    EXPECT_TRUE(g.addAbsolute("a", 1.0, Pose3::Identity(), cov));
    EXPECT_TRUE(g.addAbsolute("b", 1.0, b, cov));
  }
  static GraphOptions options() {
    GraphOptions o;
    o.use_imu = false;
    o.robust_loss = false;  // the weighted mean is then exact
    o.max_iterations = 50;
    o.time_budget = 10.0;
    return o;
  }
  double xAfter(const std::map<std::string, double>& w) {
    EXPECT_TRUE(g.solve(w).ok);
    Pose3 p;
    EXPECT_TRUE(g.poseAt(1.0, &p));
    return p.translation().x();
  }
};

}  // namespace

TEST(GraphWeights, WeightsScaleEachSensorsFactors) {
  TwoSensors s;
  // The motion model between the nodes is far weaker than the two 1 cm measurements.
  EXPECT_NEAR(s.xAfter({{"a", 1.0}, {"b", 1.0}}), 0.5, 0.01);
  EXPECT_NEAR(s.xAfter({{"a", 1.0}, {"b", 0.25}}), 0.2, 0.01);  // 0.25 / (1 + 0.25)
  EXPECT_NEAR(s.xAfter({{"a", 0.25}, {"b", 1.0}}), 0.8, 0.01);
}

TEST(GraphWeights, AMissingSensorKeepsItsLastWeight) {
  TwoSensors s;
  EXPECT_NEAR(s.xAfter({{"a", 1.0}, {"b", 0.25}}), 0.2, 0.01);
  // "b" stops reporting: its factor keeps 0.25; it neither vanishes (x = 0) nor regains 1.
  EXPECT_NEAR(s.xAfter({{"a", 1.0}}), 0.2, 0.01);
  EXPECT_NEAR(s.xAfter({}), 0.2, 0.01);
  // Back with a weight: that one applies again.
  EXPECT_NEAR(s.xAfter({{"a", 1.0}, {"b", 1.0}}), 0.5, 0.01);
}

TEST(GraphWeights, NeverWeightedFactorsCountFully) {
  TwoSensors s;
  EXPECT_NEAR(s.xAfter({}), 0.5, 0.01);
  EXPECT_NEAR(s.xAfter({{"other", 0.01}}), 0.5, 0.01);
  // A zero weight takes the factor out.
  EXPECT_NEAR(s.xAfter({{"b", 0.0}}), 0.0, 0.01);
}
