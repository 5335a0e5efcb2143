// Tests of the Umeyama SE(3)/Sim(3) alignment and the other alignment modes (core::eval).
#include "dynamic_fusion_slam/core/eval/alignment.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <random>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::eval;

namespace {

Mat3 randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

std::vector<Vec3> randomPoints(std::mt19937& rng, int count, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  std::vector<Vec3> p(static_cast<std::size_t>(count));
  for (Vec3& x : p) x = Vec3(u(rng), u(rng), u(rng));
  return p;
}

}  // namespace

TEST(EvalAlignment, UmeyamaRecoversRandomSe3) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 R = randomRotation(rng);
    const Vec3 t(std::uniform_real_distribution<double>(-50, 50)(rng), 3.0 * trial, -7.5);
    const std::vector<Vec3> src = randomPoints(rng, 30, 10.0);
    std::vector<Vec3> dst;
    for (const Vec3& p : src) dst.push_back(R * p + t);
    const Alignment a = umeyama(src, dst, false);
    ASSERT_TRUE(a.ok) << a.error;
    EXPECT_LT((a.rotation - R).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((a.translation - t).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_DOUBLE_EQ(a.scale, 1.0);
    EXPECT_FALSE(a.degenerate);
  }
}

TEST(EvalAlignment, UmeyamaRecoversRandomSim3) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 R = randomRotation(rng);
    const Vec3 t(1.0 * trial, -2.0, 0.5);
    const double s = std::uniform_real_distribution<double>(0.2, 5.0)(rng);
    const std::vector<Vec3> src = randomPoints(rng, 25, 3.0);
    std::vector<Vec3> dst;
    for (const Vec3& p : src) dst.push_back(s * R * p + t);
    const Alignment a = umeyama(src, dst, true);
    ASSERT_TRUE(a.ok) << a.error;
    EXPECT_LT((a.rotation - R).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((a.translation - t).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(a.scale, s, 1e-9);
    for (std::size_t i = 0; i < src.size(); ++i) EXPECT_LT((a.apply(src[i]) - dst[i]).norm(), 1e-9);
  }
}

TEST(EvalAlignment, MatchesEigenUmeyamaOnNoisyData) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Mat3 R = randomRotation(rng);
  const Vec3 t(1, 2, 3);
  const std::vector<Vec3> src = randomPoints(rng, 100, 5.0);
  Eigen::Matrix3Xd S(3, 100), D(3, 100);
  std::vector<Vec3> dst;
  for (std::size_t i = 0; i < src.size(); ++i) {
    dst.push_back(1.3 * R * src[i] + t + Vec3(noise(rng), noise(rng), noise(rng)));
    S.col(static_cast<long>(i)) = src[i];
    D.col(static_cast<long>(i)) = dst.back();
  }
  for (bool with_scale : {false, true}) {
    const Eigen::Matrix4d ref = Eigen::umeyama(S, D, with_scale);
    const Alignment a = umeyama(src, dst, with_scale);
    ASSERT_TRUE(a.ok);
    const double s = with_scale ? a.scale : 1.0;
    EXPECT_LT(((s * a.rotation) - ref.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((a.translation - ref.topRightCorner<3, 1>()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(EvalAlignment, ReflectionFixGivesAProperRotation) {
  // dst is a mirror image of src: the unconstrained orthogonal fit is a reflection.
  std::mt19937 rng(11);
  const std::vector<Vec3> src = randomPoints(rng, 40, 2.0);
  std::vector<Vec3> dst;
  for (const Vec3& p : src) dst.push_back(Vec3(-p.x(), p.y(), p.z()));
  const Alignment a = umeyama(src, dst, false);
  ASSERT_TRUE(a.ok);
  EXPECT_NEAR(a.rotation.determinant(), 1.0, 1e-12);
  EXPECT_LT((a.rotation * a.rotation.transpose() - Mat3::Identity()).norm(), 1e-12);
  Eigen::Matrix3Xd S(3, 40), D(3, 40);
  for (int i = 0; i < 40; ++i) {
    S.col(i) = src[static_cast<std::size_t>(i)];
    D.col(i) = dst[static_cast<std::size_t>(i)];
  }
  const Eigen::Matrix4d ref = Eigen::umeyama(S, D, false);
  EXPECT_LT((a.rotation - ref.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(EvalAlignment, PlanarPointsStillGiveTheRotation) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4, 4);
  const Mat3 R = randomRotation(rng);
  std::vector<Vec3> src, dst;
  for (int i = 0; i < 20; ++i) {
    src.emplace_back(u(rng), u(rng), 0.0);
    dst.push_back(R * src.back() + Vec3(0.5, 0, 0));
  }
  const Alignment a = umeyama(src, dst, false);
  ASSERT_TRUE(a.ok);
  EXPECT_LT((a.rotation - R).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_FALSE(a.degenerate);
}

TEST(EvalAlignment, CollinearPointsAreFlaggedDegenerateButFit) {
  std::vector<Vec3> src, dst;
  for (int i = 0; i < 10; ++i) {
    src.emplace_back(0.5 * i, 0, 0);
    dst.emplace_back(1.0, 0.5 * i + 2.0, 0);  // rotated 90 deg about z and shifted
  }
  const Alignment a = umeyama(src, dst, false);
  ASSERT_TRUE(a.ok);
  EXPECT_TRUE(a.degenerate);
  for (std::size_t i = 0; i < src.size(); ++i) EXPECT_LT((a.apply(src[i]) - dst[i]).norm(), 1e-9);
}

TEST(EvalAlignment, BadInput) {
  std::vector<Vec3> two{Vec3(0, 0, 0), Vec3(1, 0, 0)};
  EXPECT_NE(umeyama(two, two, false).error.find("at least 3"), std::string::npos);
  std::vector<Vec3> three{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_NE(umeyama(three, two, false).error.find("differ in size"), std::string::npos);
  std::vector<Vec3> same(4, Vec3(1, 2, 3));
  EXPECT_NE(umeyama(same, same, true).error.find("scale undefined"), std::string::npos);
  std::vector<Vec3> nan = three;
  nan[1].y() = std::nan("");
  EXPECT_NE(umeyama(nan, three, false).error.find("non-finite"), std::string::npos);
  EXPECT_FALSE(alignTrajectories(Trajectory(), Trajectory(), AlignmentMode::SE3).ok);
  EXPECT_FALSE(alignTrajectories(Trajectory(2), Trajectory(2), AlignmentMode::SE3).ok);
  EXPECT_FALSE(alignTrajectories(Trajectory(2), Trajectory(3), AlignmentMode::None).ok);
}

TEST(EvalAlignment, NoneAndFirstPoseModes) {
  Trajectory gt(2), est(2);
  gt[0].pose = Pose3::Identity();
  gt[0].pose.linear() = Eigen::AngleAxisd(0.5, Vec3::UnitZ()).toRotationMatrix();
  gt[0].pose.translation() = Vec3(1, 2, 3);
  est[0].pose = Pose3::Identity();
  est[0].pose.translation() = Vec3(-1, 0, 0);
  gt[1].pose = gt[0].pose;
  est[1].pose = est[0].pose;
  const Alignment none = alignTrajectories(gt, est, AlignmentMode::None);
  ASSERT_TRUE(none.ok);
  EXPECT_TRUE(none.rotation.isIdentity());
  const Alignment first = alignTrajectories(gt, est, AlignmentMode::FirstPose);
  ASSERT_TRUE(first.ok);
  const Pose3 mapped = first.apply(est[0].pose);
  EXPECT_LT((mapped.matrix() - gt[0].pose.matrix()).norm(), 1e-12);
  AlignmentMode m;
  EXPECT_TRUE(parseAlignmentMode("sim3", &m));
  EXPECT_EQ(m, AlignmentMode::Sim3);
  EXPECT_FALSE(parseAlignmentMode("umeyama", &m));
  EXPECT_STREQ(alignmentModeName(AlignmentMode::FirstPose), "first");
}
