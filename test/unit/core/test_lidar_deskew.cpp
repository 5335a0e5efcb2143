// Deskew: a synthetic sweep distorted by a known motion is undone, from the IMU gyro and from
// constant velocity; bad IMU input is refused.
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/lidar/deskew.h"
#include "dynamic_fusion_slam/core/lidar/preprocessing.h"

#include "core/test_lidar_synthetic.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::lidar;

namespace {

struct Distorted {
  LidarSweep sweep;
  std::vector<Vec3> truth_world;
  Pose3 T_w_start, T_w_end;
  double duration = 0;
};

// 1.5 m/s forward, 1.2 rad/s yaw (fast turn), in the room.
Distorted makeDistorted() {
  Distorted d;
  const auto world = dfs_test::roomWorld();
  dfs_test::SensorModel s;
  auto traj = [](double tau) { return dfs_test::makePose(-1.0 + 1.5 * tau, 0.5, 0.0, 0.2 + 1.2 * tau); };
  d.sweep = dfs_test::simulateSweep(world, s, traj, 100.0, &d.truth_world);
  d.duration = 0.1 * (s.columns - 1) / s.columns;
  d.T_w_start = traj(0.0);
  d.T_w_end = traj(d.duration);
  return d;
}

// Max and RMS distance of the deskewed points to their truth in the end frame.
void errors(const Distorted& d, const SweepMotion& m, double* max_err, double* rms, double* raw_max) {
  // Deskew points one by one with the motion table (the organised scan loses the index).
  *max_err = *rms = *raw_max = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < d.sweep.points.size(); ++i) {
    const auto& p = d.sweep.points[i];
    if (!std::isfinite(p.x)) continue;
    const Vec3 truth = d.T_w_end.inverse() * d.truth_world[i];
    const Vec3 raw(p.x, p.y, p.z);
    const Vec3 q = m.endFromTime(p.time) * raw;
    *max_err = std::max(*max_err, (q - truth).norm());
    *raw_max = std::max(*raw_max, (raw - truth).norm());
    *rms += (q - truth).squaredNorm();
    ++n;
  }
  *rms = std::sqrt(*rms / n);
}

}  // namespace

TEST(LidarDeskew, ConstantVelocityUndoesKnownMotion) {
  const Distorted d = makeDistorted();
  const SweepMotion m = SweepMotion::constantVelocity(d.T_w_start.inverse() * d.T_w_end, d.duration);
  double mx, rms, raw;
  errors(d, m, &mx, &rms, &raw);
  std::printf("constant velocity: raw max %.3f m -> max %.4f m, rms %.4f m\n", raw, mx, rms);
  EXPECT_GT(raw, 0.5);     // the distortion is real
  EXPECT_LT(mx, 0.02);     // screw vs. linear translation + table interpolation
  EXPECT_LT(rms, 0.005);
}

TEST(LidarDeskew, ImuRotationUndoesKnownMotion) {
  const Distorted d = makeDistorted();
  // 200 Hz gyro of the yaw rate, IMU rotated 90 deg about x w.r.t. the LiDAR.
  const Mat3 R_lidar_imu = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  std::vector<ImuSample> imu;
  for (double t = 99.95; t < 100.2; t += 0.005) {
    ImuSample s;
    s.t = t;
    s.gyro = R_lidar_imu.transpose() * Vec3(0, 0, 1.2);
    imu.push_back(s);
  }
  const Pose3 T_se = d.T_w_start.inverse() * d.T_w_end;
  SweepMotion m;
  std::string why;
  ASSERT_TRUE(SweepMotion::fromImu(imu, d.sweep.stamp, d.duration, R_lidar_imu, T_se.translation(), &m, &why)) << why;
  EXPECT_LT(logSO3(m.startToEnd().linear().transpose() * T_se.linear()).norm(), 1e-6);
  double mx, rms, raw;
  errors(d, m, &mx, &rms, &raw);
  std::printf("imu: raw max %.3f m -> max %.4f m, rms %.4f m\n", raw, mx, rms);
  EXPECT_LT(mx, 0.02);
  EXPECT_LT(rms, 0.005);

  // The in-place deskew of an organised scan gives the same points.
  OrganizedScan scan;
  PreprocessOptions po;
  PreprocessStats st;
  ASSERT_TRUE(organizeSweep(d.sweep, po, &scan, &st, &why)) << why;
  OrganizedScan copy = scan;
  deskewToEnd(&scan, m);
  for (std::size_t r = 0; r < scan.rings.size(); ++r) {
    for (std::size_t i = 0; i < scan.rings[r].size(); i += 97) {
      const auto& a = copy.rings[r][i];
      const Vec3 expect = m.endFromTime(a.time) * Vec3(a.x, a.y, a.z);
      EXPECT_NEAR((Vec3(scan.rings[r][i].x, scan.rings[r][i].y, scan.rings[r][i].z) - expect).norm(), 0.0, 1e-4);
    }
  }
}

TEST(LidarDeskew, EndPoseIsIdentityAndStartIsInverseMotion) {
  const Pose3 T = dfs_test::makePose(0.1, 0.02, 0.0, 0.05);
  const SweepMotion m = SweepMotion::constantVelocity(T, 0.1);
  EXPECT_TRUE(m.endFromTime(0.1).isApprox(Pose3::Identity(), 1e-6));
  EXPECT_TRUE(m.endFromTime(0.0).isApprox(T.inverse(), 1e-6));
  EXPECT_TRUE(scaleMotion(T, 1.0).isApprox(T, 1e-12));
  EXPECT_TRUE(scaleMotion(T, 0.0).isApprox(Pose3::Identity(), 1e-12));
  EXPECT_TRUE(SweepMotion().isIdentity());
  EXPECT_TRUE(SweepMotion::constantVelocity(T, 0.0).isIdentity());
}

TEST(LidarDeskew, BadImuRefused) {
  SweepMotion m;
  std::string why;
  std::vector<ImuSample> imu(5);
  for (int i = 0; i < 5; ++i) imu[i].t = 10.0 + 0.03 * i;
  EXPECT_TRUE(SweepMotion::fromImu(imu, 10.0, 0.1, Mat3::Identity(), Vec3::Zero(), &m, &why)) << why;
  auto shuffled = imu;
  std::swap(shuffled[1], shuffled[3]);
  EXPECT_FALSE(SweepMotion::fromImu(shuffled, 10.0, 0.1, Mat3::Identity(), Vec3::Zero(), &m, &why));
  EXPECT_NE(why.find("increasing"), std::string::npos);
  auto dup = imu;
  dup[2].t = dup[1].t;
  EXPECT_FALSE(SweepMotion::fromImu(dup, 10.0, 0.1, Mat3::Identity(), Vec3::Zero(), &m, &why));
  EXPECT_FALSE(SweepMotion::fromImu({}, 10.0, 0.1, Mat3::Identity(), Vec3::Zero(), &m, &why));
  EXPECT_FALSE(SweepMotion::fromImu(imu, 20.0, 0.1, Mat3::Identity(), Vec3::Zero(), &m, &why));  // no overlap
  EXPECT_NE(why.find("cover"), std::string::npos);
  auto nan = imu;
  for (auto& s : nan) s.gyro.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(SweepMotion::fromImu(nan, 10.0, 0.1, Mat3::Identity(), Vec3::Zero(), &m, &why));
  EXPECT_FALSE(SweepMotion::fromImu(imu, 10.0, 0.0, Mat3::Identity(), Vec3::Zero(), &m, &why));
}
