// Tests of the TUM trajectory and covariance side-file I/O (core::eval).
#include "dynamic_fusion_slam/core/eval/covariance_io.h"
#include "dynamic_fusion_slam/core/eval/tum_io.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::eval;

namespace {

Pose3 makePose(double x, double y, double z, double ax, double ay, double az, double angle) {
  Pose3 p = Pose3::Identity();
  p.linear() = Eigen::AngleAxisd(angle, Vec3(ax, ay, az).normalized()).toRotationMatrix();
  p.translation() = Vec3(x, y, z);
  return p;
}

}  // namespace

TEST(EvalTumIo, FormatRoundTripKeepsAllDigits) {
  EXPECT_EQ(formatRoundTrip(1403715273.26214), "1403715273.26214");
  EXPECT_EQ(formatRoundTrip(0.5), "0.5");
  EXPECT_EQ(formatRoundTrip(-2.0), "-2");
  EXPECT_EQ(formatRoundTrip(50.0), "50");
  EXPECT_EQ(formatRoundTrip(123456.0), "123456");
  EXPECT_EQ(formatRoundTrip(0.0), "0");
  EXPECT_EQ(formatRoundTrip(1e-7), "1e-07");
  EXPECT_EQ(formatRoundTrip(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(formatRoundTrip(std::nan("")), "nan");
}

TEST(EvalTumIo, WriteThenReadIsExact) {
  Trajectory traj;
  for (int i = 0; i < 5; ++i) {
    StampedPose sp;
    sp.t = 1403715273.26214 + 0.05 * i;
    sp.pose = makePose(0.878895 + i, 2.1834 - 0.1 * i, 0.948427, 1, 2, 3, 0.3 * i + 0.1);
    traj.push_back(sp);
  }
  std::stringstream ss;
  writeTum(ss, traj, "test trajectory");
  EXPECT_EQ(ss.str().rfind("# test trajectory\n1403715273.26214 ", 0), 0u) << ss.str();
  const TumReadResult r = readTum(ss);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.trajectory.size(), traj.size());
  for (std::size_t i = 0; i < traj.size(); ++i) {
    EXPECT_EQ(r.trajectory[i].t, traj[i].t);  // exact: shortest round-trip text
    EXPECT_TRUE(r.trajectory[i].pose.translation() == traj[i].pose.translation());
    EXPECT_LT((r.trajectory[i].pose.linear() - traj[i].pose.linear()).norm(), 1e-14);
  }
}

TEST(EvalTumIo, CommentsBlankLinesAndCommas) {
  std::istringstream in(
      "# timestamp tx ty tz qx qy qz qw\n"
      "\n"
      "   \n"
      "1.0 1 2 3 0 0 0 1  # trailing comment\n"
      "2.0,4,5,6,0,0,0.7071067811865476,0.7071067811865476\n");
  const TumReadResult r = readTum(in);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.trajectory.size(), 2u);
  EXPECT_EQ(r.lines_total, 5u);
  EXPECT_EQ(r.skipped_malformed, 0u);
  EXPECT_DOUBLE_EQ(r.trajectory[0].pose.translation().y(), 2.0);
  // 90 degrees about z: x axis maps to y.
  const Vec3 x = r.trajectory[1].pose.linear() * Vec3::UnitX();
  EXPECT_NEAR(x.y(), 1.0, 1e-12);
  EXPECT_NEAR(r.trajectory[1].pose.translation().z(), 6.0, 0.0);
}

TEST(EvalTumIo, MalformedAndNonFiniteLinesAreSkippedAndCounted) {
  std::istringstream in(
      "1.0 0 0 0 0 0 0 1\n"
      "2.0 0 0 0 0 0 1\n"           // 7 fields
      "3.0 0 0 abc 0 0 0 1\n"       // text
      "4.0 0 0 0 0 0 0 2\n"         // quaternion norm 2
      "5.0 nan 0 0 0 0 0 1\n"       // NaN
      "6.0 0 inf 0 0 0 0 1\n"       // Inf
      "7.0 0 0 0 0 0 0 1 9\n"       // 9 fields
      "8.0 0 0 0 0 0 0 1.000001\n");  // norm within tolerance: accepted and normalised
  const TumReadResult r = readTum(in);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.trajectory.size(), 2u);
  EXPECT_EQ(r.skipped_malformed, 4u);
  EXPECT_EQ(r.skipped_nonfinite, 2u);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_NE(r.problems[0].find("line 2"), std::string::npos) << r.problems[0];
  EXPECT_NEAR(Eigen::Quaterniond(r.trajectory[1].pose.linear()).norm(), 1.0, 1e-15);
}

TEST(EvalTumIo, EmptyAndAllBadInputIsAnError) {
  std::istringstream empty("");
  const TumReadResult r = readTum(empty);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("no poses"), std::string::npos);

  std::istringstream bad("# only a comment\n1 nan 0 0 0 0 0 1\n");
  const TumReadResult r2 = readTum(bad);
  EXPECT_FALSE(r2.ok);
  EXPECT_EQ(r2.skipped_nonfinite, 1u);
}

TEST(EvalTumIo, MissingFileNamesThePath) {
  const TumReadResult r = readTumFile("/nonexistent/dir/traj.tum");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("/nonexistent/dir/traj.tum"), std::string::npos);
}

TEST(EvalTumIo, UnsortedStampsFailOrAreSorted) {
  const std::string text =
      "2.0 2 0 0 0 0 0 1\n"
      "1.0 1 0 0 0 0 0 1\n"
      "3.0 3 0 0 0 0 0 1\n"
      "3.0 9 0 0 0 0 0 1\n";
  std::istringstream in1(text);
  const TumReadResult r1 = readTum(in1);
  EXPECT_FALSE(r1.ok);
  EXPECT_FALSE(r1.sorted);
  EXPECT_NE(r1.error.find("not strictly increasing"), std::string::npos);

  TumReadOptions opt;
  opt.sort_if_unsorted = true;
  std::istringstream in2(text);
  const TumReadResult r2 = readTum(in2, opt);
  ASSERT_TRUE(r2.ok) << r2.error;
  EXPECT_FALSE(r2.sorted);
  ASSERT_EQ(r2.trajectory.size(), 3u);
  EXPECT_EQ(r2.duplicates_dropped, 1u);
  EXPECT_DOUBLE_EQ(r2.trajectory[0].t, 1.0);
  EXPECT_DOUBLE_EQ(r2.trajectory[2].pose.translation().x(), 3.0);  // first of the duplicates
}

TEST(EvalTumIo, FileRoundTrip) {
  Trajectory traj(3);
  for (int i = 0; i < 3; ++i) {
    traj[i].t = 10.0 + i;
    traj[i].pose = makePose(i, 0, 0, 0, 0, 1, 0.1 * i);
  }
  const std::string path = ::testing::TempDir() + "eval_tum_io_roundtrip.tum";
  std::string error;
  ASSERT_TRUE(writeTumFile(path, traj, &error)) << error;
  const TumReadResult r = readTumFile(path);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.trajectory.size(), 3u);
  std::remove(path.c_str());
  EXPECT_FALSE(writeTumFile("/nonexistent/dir/x.tum", traj, &error));
  EXPECT_NE(error.find("cannot write"), std::string::npos);
}

TEST(EvalCovarianceIo, ReadsValidAndSkipsBadLines) {
  std::istringstream in(
      "# t c00 c01 c02 c10 c11 c12 c20 c21 c22\n"
      "2.0 4 0 0 0 4 0 0 0 4\n"
      "1.0 1 0.5 0 0.5 2 0 0 0 3\n"
      "3.0 1 0.5 0 0.4 2 0 0 0 3\n"   // asymmetric
      "4.0 1 0 0 0 1 0 0 0\n"         // 9 numbers
      "5.0 1 0 0 0 nan 0 0 0 1\n");   // NaN
  const CovarianceReadResult r = readCovariances(in);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.covariances.size(), 2u);
  EXPECT_DOUBLE_EQ(r.covariances[0].t, 1.0);  // sorted
  EXPECT_DOUBLE_EQ(r.covariances[0].covariance(0, 1), 0.5);
  EXPECT_DOUBLE_EQ(r.covariances[0].covariance(2, 2), 3.0);
  EXPECT_EQ(r.skipped_malformed, 2u);
  EXPECT_EQ(r.skipped_nonfinite, 1u);

  std::stringstream ss;
  writeCovariances(ss, r.covariances);
  const CovarianceReadResult back = readCovariances(ss);
  ASSERT_TRUE(back.ok);
  EXPECT_TRUE(back.covariances[1].covariance == r.covariances[1].covariance);

  std::istringstream none("# nothing\n");
  EXPECT_FALSE(readCovariances(none).ok);
  EXPECT_FALSE(readCovariancesFile("/nonexistent/x.cov").ok);
}
