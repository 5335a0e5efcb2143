// Tests of the time association of estimates to ground truth (core::eval).
#include "dynamic_fusion_slam/core/eval/association.h"
#include "dynamic_fusion_slam/core/eval/ate.h"

#include <gtest/gtest.h>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::eval;

namespace {

StampedPose at(double t, double x, double yaw) {
  StampedPose sp;
  sp.t = t;
  sp.pose = Pose3::Identity();
  sp.pose.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  sp.pose.translation() = Vec3(x, 0.0, 0.0);
  return sp;
}

/// Ground truth at 10 Hz on [0, 1] s: x = t [m], yaw = t [rad].
Trajectory groundTruth() {
  Trajectory gt;
  for (int i = 0; i <= 10; ++i) gt.push_back(at(0.1 * i, 0.1 * i, 0.1 * i));
  return gt;
}

}  // namespace

TEST(EvalAssociation, NearestWithinMaxDt) {
  const Trajectory gt = groundTruth();
  Trajectory est{at(0.005, 0, 0), at(0.11, 0, 0), at(0.25, 0, 0), at(0.31, 0, 0), at(5.0, 0, 0)};
  const Association a = associate(gt, est);  // max_dt 0.02
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_EQ(a.est.size(), 3u);
  EXPECT_EQ(a.unmatched, 2u);  // 0.25 is 0.05 from both neighbours, 5.0 is outside
  EXPECT_EQ(a.est_index, (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_EQ(a.gt_index, (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_NEAR(a.gt[2].pose.translation().x(), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(a.est[2].t, 0.31);
  EXPECT_EQ(a.interpolated, 0u);
}

TEST(EvalAssociation, TimeOffsetShiftsTheEstimate) {
  const Trajectory gt = groundTruth();
  Trajectory est{at(-99.9, 0, 0), at(-99.8, 0, 0)};
  AssociationOptions opt;
  opt.time_offset = 100.0;
  const Association a = associate(gt, est, opt);
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_EQ(a.est.size(), 2u);
  EXPECT_EQ(a.gt_index, (std::vector<std::size_t>{1, 2}));
  EXPECT_NEAR(a.est[0].t, 0.1, 1e-9);
}

TEST(EvalAssociation, InterpolationLinearAndSlerp) {
  const Trajectory gt = groundTruth();
  const Trajectory est{at(0.0, 0, 0), at(0.25, 0, 0), at(0.97, 0, 0), at(1.0, 0, 0)};
  AssociationOptions opt;
  opt.interpolate = true;
  opt.max_interpolation_gap = 0.11;  // 0.3 - 0.2 is 0.10000000000000003 in binary
  const Association a = associate(gt, est, opt);
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_EQ(a.est.size(), 4u);
  EXPECT_NEAR(a.gt[1].pose.translation().x(), 0.25, 1e-12);
  EXPECT_NEAR(rotationAngle(a.gt[1].pose.linear()), 0.25, 1e-12);
  EXPECT_NEAR(a.gt[2].pose.translation().x(), 0.97, 1e-12);
  EXPECT_NEAR(a.gt[0].pose.translation().x(), 0.0, 1e-12);
  EXPECT_NEAR(a.gt[3].pose.translation().x(), 1.0, 1e-12);  // last stamp: nearest
  EXPECT_EQ(a.interpolated, 3u);
}

TEST(EvalAssociation, InterpolationGapTooLargeFallsBackToNearest) {
  Trajectory gt{at(0.0, 0, 0), at(1.0, 1, 0)};
  Trajectory est{at(0.01, 0, 0), at(0.5, 0, 0)};
  AssociationOptions opt;
  opt.interpolate = true;
  opt.max_interpolation_gap = 0.5;
  const Association a = associate(gt, est, opt);
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_EQ(a.est.size(), 1u);  // 0.01 -> nearest 0.0; 0.5 has no partner
  EXPECT_EQ(a.interpolated, 0u);
  EXPECT_DOUBLE_EQ(a.gt[0].t, 0.0);
}

TEST(EvalAssociation, BadInputGivesClearErrors) {
  const Trajectory gt = groundTruth();
  const Trajectory empty;
  EXPECT_NE(associate(empty, gt).error.find("ground truth is empty"), std::string::npos);
  EXPECT_NE(associate(gt, empty).error.find("estimate is empty"), std::string::npos);

  Trajectory unsorted{at(0.2, 0, 0), at(0.1, 0, 0)};
  EXPECT_NE(associate(gt, unsorted).error.find("estimate stamps"), std::string::npos);
  EXPECT_NE(associate(unsorted, gt).error.find("ground-truth stamps"), std::string::npos);

  Trajectory later{at(50.0, 0, 0), at(51.0, 0, 0)};
  const Association a = associate(gt, later);
  EXPECT_FALSE(a.ok);
  EXPECT_NE(a.error.find("no overlap"), std::string::npos) << a.error;
  EXPECT_NE(a.error.find("50 .. 51"), std::string::npos) << a.error;

  AssociationOptions bad;
  bad.max_dt = -1.0;
  EXPECT_NE(associate(gt, gt, bad).error.find("max_dt"), std::string::npos);
  bad = AssociationOptions();
  bad.time_offset = std::nan("");
  EXPECT_FALSE(associate(gt, gt, bad).ok);
}

TEST(EvalAssociation, SinglePoseWorks) {
  Trajectory gt{at(1.0, 0, 0)};
  Trajectory est{at(1.01, 0, 0)};
  const Association a = associate(gt, est);
  ASSERT_TRUE(a.ok) << a.error;
  EXPECT_EQ(a.est.size(), 1u);
}

TEST(EvalAssociation, NearestIndexTiesGoToTheEarlierStamp) {
  const std::vector<double> s{0.0, 1.0, 2.0};
  EXPECT_EQ(nearestIndex(s, -5.0), 0u);
  EXPECT_EQ(nearestIndex(s, 0.5), 0u);
  EXPECT_EQ(nearestIndex(s, 0.6), 1u);
  EXPECT_EQ(nearestIndex(s, 7.0), 2u);
}
