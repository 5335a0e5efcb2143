// Real IMU: preintegration over consecutive 0.5 s windows of EuRoC V1_02_medium, started from the
// ground-truth state and biases, against the ground-truth end state (the must-show).
#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include "core/euroc_imu_loader.h"
#include "quantile.h"
#include "test_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace dynamic_fusion_slam::core;

namespace {

using dfs_test::quantile;

struct EurocData {
  std::vector<ImuSample> imu;
  std::vector<dfs_test::euroc::GtState> gt;
};

bool load(EurocData* d, std::string* why) {
  const std::string imu_csv = dfs_test::dataPath("euroc_v1_02_imu_gt/imu0/data.csv");
  const std::string gt_csv = dfs_test::dataPath("euroc_v1_02_imu_gt/gt0/data.csv");
  const std::int64_t origin = dfs_test::euroc::firstStampNs(imu_csv);
  if (origin < 0) {
    *why = "no stamp in " + imu_csv;
    return false;
  }
  return dfs_test::euroc::loadImuCsv(imu_csv, origin, &d->imu, why) &&
         dfs_test::euroc::loadGroundTruthCsv(gt_csv, origin, &d->gt, why);
}

}  // namespace

TEST(ImuEuroc, FramesAreTheBodyFrame) {
  DFS_REQUIRE_DATA("euroc_v1_02_imu_gt");
  // The state ground truth is of the IMU ("RS": sensor S in world R); gt0/sensor.yaml gives its
  // T_BS. imu0/sensor.yaml (absent in this extract) is the identity in every EuRoC sequence.
  Eigen::Isometry3d T_BS;
  ASSERT_TRUE(dfs_test::euroc::loadTBS(dfs_test::dataPath("euroc_v1_02_imu_gt/gt0/sensor.yaml"), &T_BS));
  EXPECT_NEAR((T_BS.matrix() - Eigen::Matrix4d::Identity()).norm(), 0.0, 1e-12);
  const std::string imu_yaml = dfs_test::dataPath("euroc_v1_02_imu_gt/imu0/sensor.yaml");
  if (dfs_test::exists(imu_yaml)) {
    ASSERT_TRUE(dfs_test::euroc::loadTBS(imu_yaml, &T_BS));
    EXPECT_NEAR((T_BS.matrix() - Eigen::Matrix4d::Identity()).norm(), 0.0, 1e-12);
  }
}

TEST(ImuEuroc, HalfSecondWindowsReproduceGroundTruth) {
  DFS_REQUIRE_DATA("euroc_v1_02_imu_gt");
  EurocData d;
  std::string why;
  ASSERT_TRUE(load(&d, &why)) << why;
  ASSERT_GT(d.imu.size(), 1000u);
  ASSERT_GT(d.gt.size(), 100u);

  const PreintegrationOptions options;  // ADIS16448 densities (EuRoC's imu0/sensor.yaml values)
  ASSERT_EQ(options.validate(), "");
  const double window = 0.5;
  std::vector<double> pos_err, rot_err_deg, vel_err, sd_pos_err, nees;
  std::size_t i = 0;
  while (true) {
    const NavState& xi = d.gt[i].state;
    // The ground-truth row closest to t_i + window.
    std::size_t j = i;
    while (j + 1 < d.gt.size() && d.gt[j + 1].state.t <= xi.t + window + 1e-6) ++j;
    if (j == i || d.gt[j].state.t > d.imu.back().t) break;
    if (xi.t < d.imu.front().t) {
      i = j;
      continue;
    }
    const NavState& xj = d.gt[j].state;
    ImuPreintegration pre(options, xi.gyro_bias, xi.accel_bias);
    ASSERT_TRUE(pre.integrateInterval(d.imu, xi.t, xj.t, &why)) << why << " at t=" << xi.t;
    ASSERT_NEAR(pre.deltaTime(), xj.t - xi.t, 1e-9);
    const NavState pred = pre.predict(xi);
    pos_err.push_back((pred.pose.translation() - xj.pose.translation()).norm());
    rot_err_deg.push_back(logSO3(pred.pose.linear().transpose() * xj.pose.linear()).norm() * 180.0 / M_PI);
    vel_err.push_back((pred.velocity - xj.velocity).norm());
    const Vec9 r = pre.residual(xi, xj);
    nees.push_back(r.dot(pre.covariance9().ldlt().solve(r)));
    // The strapdown integrator on the same samples, for comparison.
    NavState sd = xi;
    const std::vector<ImuSample> slice = sliceImuSamples(d.imu, xi.t, xj.t);
    for (std::size_t k = 1; k < slice.size(); ++k) ASSERT_TRUE(strapdownStep(sd, slice[k - 1], slice[k]));
    sd_pos_err.push_back((sd.pose.translation() - xj.pose.translation()).norm());
    i = j;
  }
  ASSERT_GE(pos_err.size(), 60u);
  std::printf("[ImuEuroc] %zu windows of %.2f s: position error median %.4f m p90 %.4f m max %.4f m\n",
              pos_err.size(), window, quantile(pos_err, 0.5), quantile(pos_err, 0.9),
              quantile(pos_err, 1.0));
  std::printf("[ImuEuroc] rotation error median %.4f deg p90 %.4f deg max %.4f deg\n",
              quantile(rot_err_deg, 0.5), quantile(rot_err_deg, 0.9), quantile(rot_err_deg, 1.0));
  std::printf("[ImuEuroc] velocity error median %.4f m/s p90 %.4f m/s; strapdown position median %.4f m\n",
              quantile(vel_err, 0.5), quantile(vel_err, 0.9), quantile(sd_pos_err, 0.5));
  std::printf("[ImuEuroc] NEES (9 dof, IMU noise only) median %.1f\n", quantile(nees, 0.5));
  EXPECT_LT(quantile(pos_err, 0.5), 0.02);
  EXPECT_LT(quantile(rot_err_deg, 0.5), 0.2);
}

TEST(ImuEuroc, GroundTruthBiasesBeatZeroBiases) {
  DFS_REQUIRE_DATA("euroc_v1_02_imu_gt");
  EurocData d;
  std::string why;
  ASSERT_TRUE(load(&d, &why)) << why;
  // The first-order bias correction from zero-bias deltas reaches the re-integrated result.
  std::vector<double> err_zero, err_corr, err_reint;
  for (std::size_t i = 0; i + 20 < d.gt.size(); i += 20) {
    NavState xi = d.gt[i].state;
    const NavState& xj = d.gt[i + 20].state;
    if (xi.t < d.imu.front().t || xj.t > d.imu.back().t) continue;
    ImuPreintegration pre(PreintegrationOptions(), Vec3::Zero(), Vec3::Zero());
    ASSERT_TRUE(pre.integrateInterval(d.imu, xi.t, xj.t, &why)) << why;
    err_corr.push_back((pre.predict(xi).pose.translation() - xj.pose.translation()).norm());
    ImuPreintegration re = pre;
    ASSERT_TRUE(re.repropagate(xi.gyro_bias, xi.accel_bias, &why)) << why;
    err_reint.push_back((re.predict(xi).pose.translation() - xj.pose.translation()).norm());
    NavState zero = xi;
    zero.gyro_bias.setZero();
    zero.accel_bias.setZero();
    err_zero.push_back((pre.predict(zero).pose.translation() - xj.pose.translation()).norm());
  }
  ASSERT_GE(err_corr.size(), 60u);
  std::printf("[ImuEuroc] median position error: zero bias %.4f m, first-order corrected %.4f m, "
              "re-integrated %.4f m\n",
              quantile(err_zero, 0.5), quantile(err_corr, 0.5), quantile(err_reint, 0.5));
  EXPECT_LT(quantile(err_corr, 0.5), quantile(err_zero, 0.5));
  EXPECT_NEAR(quantile(err_corr, 0.5), quantile(err_reint, 0.5), 1e-3);
}
