// SlidingWindowGraph's chain frames (ChainFrame, sliding_window_graph.h): one frame per chain,
// closed by the sensor's next chain and marginalised at the next slide; chained measurements
// recover the poses through slides; the anchor's uncertainty stays in the newest pose's
// covariance after the anchor node left the window (without frames, where the anchor's pose is
// then held fixed, only when GraphOptions::anchor_uncertainty counts it).
#include "dynamic_fusion_slam/core/fusion/sliding_window_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

using namespace dynamic_fusion_slam::core;

namespace {

constexpr double kPriorVar = 1e-2;  ///< a loose first node (0.1 m)
constexpr double kTight = 1e-8;
const Mat6 kStep = Mat6::Identity() * 1e-4;

GraphOptions options(int window) {
  GraphOptions o;
  o.use_imu = false;
  o.robust_loss = false;
  o.window_size = window;
  o.max_iterations = 50;
  o.time_budget = 10.0;
  return o;
}

/// The true pose at t: 1 m/s along x, turning 0.1 rad/s.
Pose3 truth(double t) {
  Pose3 p = Pose3::Identity();
  p.translation() = Vec3(t, 0.05 * t * t, 0.0);
  p.linear() = Eigen::AngleAxisd(0.1 * t, Vec3::UnitZ()).toRotationMatrix();
  return p;
}

/// The first node at the origin moving at 1 m/s along x; its position's prior variance is
/// @p var, the rest's kTight (a loose heading would add its lever arm to every later position).
void initialise(SlidingWindowGraph* g, double var) {
  Vec15 d = Vec15::Constant(kTight);
  d.head<3>().setConstant(var);
  NavState s;
  s.velocity = Vec3(1.0, 0.0, 0.0);
  g->initialise(s, d.asDiagonal());
}

const std::map<std::string, double> kNoWeights;

double positionVariance(const GraphNode& n) {
  return n.cov.block<3, 3>(kNodeP, kNodeP).trace() / 3.0;
}

}  // namespace

TEST(ChainFrames, OneFramePerChainClosedByTheNextAndMarginalised) {
  SlidingWindowGraph g(options(10));
  initialise(&g, kTight);
  for (double t : {1.0, 2.0, 3.0}) ASSERT_NE(g.ensureNode(t), nullptr);
  const Pose3 z01 = truth(0.0).inverse() * truth(1.0);
  ASSERT_TRUE(g.addChained("lidar", 0.0, kStep, 1.0, z01, kStep));
  EXPECT_EQ(g.chainFrameCount(), 1);
  Pose3 f;
  ASSERT_TRUE(g.chainFramePose("lidar", 0.0, &f));
  EXPECT_LT(f.translation().norm(), 1e-12) << "made at the anchor node's pose";
  // The same chain: the same frame.
  ASSERT_TRUE(g.addChained("lidar", 0.0, kStep, 2.0, truth(0.0).inverse() * truth(2.0), kStep));
  EXPECT_EQ(g.chainFrameCount(), 1);
  // Another sensor has a frame of its own.
  ASSERT_TRUE(g.addChained("stereo", 0.0, kStep, 1.0, z01, kStep));
  EXPECT_EQ(g.chainFrameCount(), 2);

  // Refused: nodes not in the window, a bad covariance. A refusal closes nothing.
  EXPECT_FALSE(g.addChained("lidar", 1.5, kStep, 3.0, Pose3::Identity(), kStep));
  EXPECT_FALSE(g.addChained("lidar", 1.0, kStep, 7.0, Pose3::Identity(), kStep));
  Mat6 bad = kStep;
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(g.addChained("lidar", 1.0, kStep, 3.0, Pose3::Identity(), bad));
  EXPECT_FALSE(g.addChained("lidar", 1.0, bad, 3.0, Pose3::Identity(), kStep));
  EXPECT_FALSE(g.addChained("lidar", 3.0, kStep, 3.0, Pose3::Identity(), kStep)) << "tb after ta";
  EXPECT_EQ(g.chainFrameCount(), 2);
  EXPECT_TRUE(g.chainFramePose("lidar", 0.0, &f));

  // A new LiDAR chain closes the old frame, which the next slide marginalises.
  ASSERT_TRUE(g.addChained("lidar", 2.0, kStep, 3.0, truth(2.0).inverse() * truth(3.0), kStep));
  EXPECT_EQ(g.chainFrameCount(), 3);
  EXPECT_FALSE(g.chainFramePose("lidar", 0.0, &f));
  ASSERT_TRUE(g.chainFramePose("lidar", 2.0, &f));
  ASSERT_TRUE(g.solve(kNoWeights).ok);
  g.marginaliseExcess(kNoWeights);
  EXPECT_EQ(g.chainFrameCount(), 2);
  EXPECT_EQ(g.marginalisationFailures(), 0);
  // What the closed frame told stays in the prior: the poses do not move at the next solve.
  Pose3 p2;
  ASSERT_TRUE(g.poseAt(2.0, &p2));
  ASSERT_TRUE(g.solve(kNoWeights).ok);
  Pose3 q2;
  ASSERT_TRUE(g.poseAt(2.0, &q2));
  EXPECT_LT((p2.translation() - q2.translation()).norm(), 1e-6);
  EXPECT_LT((truth(2.0).translation() - q2.translation()).norm(), 2e-3);
}

TEST(ChainFrames, ChainedMeasurementsRecoverThePosesThroughSlides) {
  SlidingWindowGraph g(options(4));
  initialise(&g, kTight);
  double anchor = 0.0;
  for (int k = 1; k <= 16; ++k) {
    const double t = 0.5 * k;
    ASSERT_NE(g.ensureNode(t), nullptr);
    if (k % 6 == 0) anchor = t - 0.5;  // a new chain every 3 s, from the node before
    ASSERT_TRUE(g.addChained("lidar", anchor, kStep, t, truth(anchor).inverse() * truth(t), kStep)) << t;
    ASSERT_TRUE(g.solve(kNoWeights).ok) << t;
    g.marginaliseExcess(kNoWeights);
    EXPECT_LE(g.size(), 4);
    EXPECT_LE(g.chainFrameCount(), 2) << "old frames are marginalised";
    Pose3 p;
    ASSERT_TRUE(g.poseAt(t, &p));
    // The motion model (constant velocity, the truth accelerates) and the priors' linearisation
    // leave a fraction of a millimetre, as much as without frames (0.1-0.5 mm over these 8 s).
    EXPECT_LT((p.translation() - truth(t).translation()).norm(), 1e-3) << t;
    EXPECT_LT(Eigen::AngleAxisd(p.linear().transpose() * truth(t).linear()).angle(), 1e-3) << t;
  }
  EXPECT_EQ(g.marginalisationFailures(), 0);
}

TEST(ChainFrames, TheAnchorsUncertaintyStaysOnceItsNodeLeftTheWindow) {
  // One chain from node 0, whose position is known to 0.1 m and nothing else tells where the
  // robot is: every later position is as uncertain as that, however precise the chain.
  enum class Mode { Frames, HeldCounted, HeldExact };
  auto newestVariance = [](Mode mode) {
    GraphOptions o = options(3);
    o.anchor_uncertainty = mode != Mode::HeldExact;
    SlidingWindowGraph g(o);
    initialise(&g, kPriorVar);
    for (int k = 1; k <= 8; ++k) {
      const double t = k;
      EXPECT_NE(g.ensureNode(t), nullptr);
      const Pose3 z = truth(0.0).inverse() * truth(t);
      if (mode == Mode::Frames) {
        EXPECT_TRUE(g.addChained("lidar", 0.0, kStep, t, z, kStep));
      } else {
        EXPECT_TRUE(g.addRelative("lidar", 0.0, t, z, 2.0 * kStep));
      }
      EXPECT_TRUE(g.solve(kNoWeights).ok);
      g.marginaliseExcess(kNoWeights);
      EXPECT_TRUE(g.computeCovariances(kNoWeights));  // the anchor leaves with its covariance
    }
    EXPECT_EQ(g.oldest()->t, 6.0) << "the anchor node is long gone";
    EXPECT_TRUE(g.computeCovariances(kNoWeights));
    return positionVariance(*g.newest());
  };
  const double with_frames = newestVariance(Mode::Frames);
  const double counted = newestVariance(Mode::HeldCounted);
  const double exact = newestVariance(Mode::HeldExact);
  // The anchor's position variance, plus the frame-to-anchor heading error (0.01 rad) over the
  // lever arm of the chain (8 m): measured 0.0151.
  EXPECT_GT(with_frames, kPriorVar);
  EXPECT_LT(with_frames, 2.0 * kPriorVar);
  // Held fixed once the anchor left the window, the covariance still counts the anchor's
  // (GraphOptions::anchor_uncertainty): the prior's 0.01 plus the measurement's (0.0102).
  EXPECT_GT(counted, kPriorVar);
  EXPECT_LT(counted, 2.0 * kPriorVar);
  // Held as exact: only the measurement's own 2e-4 is left.
  EXPECT_LT(exact, 0.1 * kPriorVar);
}
