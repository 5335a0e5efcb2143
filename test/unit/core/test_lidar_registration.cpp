// Registration: synthetic known motion, corridor degeneracy, real small_gicp pair and KITTI
// consistency, covariance/degeneracy analysis on hand-made Hessians.
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"
#include "dynamic_fusion_slam/core/lidar/registration.h"

#include "core/test_lidar_synthetic.h"
#include "test_data.h"

#include <pcl/io/ply_io.h>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::lidar;

namespace {

double rotDeg(const Pose3& T) { return logSO3(T.linear()).norm() * 180.0 / M_PI; }

LidarOdometryOptions vlp16() {
  LidarOdometryOptions o;
  o.preprocess.num_rings = 16;
  o.preprocess.vertical_fov_min_deg = -15;
  o.preprocess.vertical_fov_max_deg = 15;
  return o;
}

LidarOdometryOptions kittiOptions() {
  LidarOdometryOptions o;
  o.preprocess.num_rings = 64;
  o.preprocess.vertical_fov_min_deg = -24.8;
  o.preprocess.vertical_fov_max_deg = 2.0;
  o.preprocess.min_range = 3.0;
  o.preprocess.max_range = 80.0;
  o.features.max_planes_per_sector = 6;
  o.features.max_edges_per_sector = 2;
  // Scan-to-scan from identity over up to 1.5 m: wide gates first, then the usual ones.
  o.registration.max_iterations = 12;
  o.registration.initial_correspondence_distance = 5.0;
  o.registration.initial_point_to_plane = 3.0;
  return o;
}

}  // namespace

TEST(LidarRegistration, RoomKnownMotionRecovered) {
  const auto world = dfs_test::roomWorld();
  dfs_test::SensorModel s;
  s.noise = 0.005;
  const Pose3 T0 = dfs_test::makePose(0.0, 0.0, 0.0, 0.0);
  const Pose3 T1 = dfs_test::makePose(0.35, -0.15, 0.03, 0.06, 0.01, -0.01);
  LidarOdometryOptions o = vlp16();
  o.deskew = false;  // sweeps taken at rest
  LidarOdometry odo(o);
  const auto sw0 = dfs_test::simulateSweep(world, s, dfs_test::staticPose(T0), 10.0);
  s.seed = 2;
  const auto sw1 = dfs_test::simulateSweep(world, s, dfs_test::staticPose(T1), 10.1);
  const LidarResult r0 = odo.process(sw0);
  EXPECT_TRUE(r0.map_initialised);
  EXPECT_FALSE(r0.valid);
  const LidarResult r1 = odo.process(sw1);
  ASSERT_TRUE(r1.valid) << r1.reason;
  const Pose3 truth = T0.inverse() * T1;
  const Pose3 err = truth.inverse() * r1.measurement.pose;
  std::printf("room: err %.4f m %.4f deg, feats %d, inl %.3f, rms %.4f, degeneracy %.3f, eig %.3g..%.3g\n",
              err.translation().norm(), rotDeg(err), r1.measurement.quality.feature_count,
              r1.measurement.quality.inlier_ratio, r1.measurement.quality.residual_rms,
              r1.measurement.quality.degeneracy, r1.measurement.quality.hessian_eigenvalues[0],
              r1.measurement.quality.hessian_eigenvalues[5]);
  EXPECT_LT(err.translation().norm(), 0.01);
  EXPECT_LT(rotDeg(err), 0.1);
  EXPECT_EQ(r1.measurement.kind, SensorKind::Lidar);
  EXPECT_FALSE(r1.measurement.absolute);
  EXPECT_LT(r1.measurement.quality.degeneracy, 0.5);
  EXPECT_GT(r1.measurement.quality.inlier_ratio, 0.8);
  // Positive definite, small covariance in a well-constrained room.
  Eigen::SelfAdjointEigenSolver<Mat6> es(r1.measurement.covariance);
  EXPECT_GT(es.eigenvalues()(0), 0.0);
  const double max_var = r1.measurement.covariance.topLeftCorner<3, 3>().diagonal().maxCoeff();
  EXPECT_LT(max_var, 1e-3);
  for (int i = 1; i < 6; ++i) {
    EXPECT_LE(r1.measurement.quality.hessian_eigenvalues[i - 1], r1.measurement.quality.hessian_eigenvalues[i]);
  }
}

TEST(LidarRegistration, CorridorFlagsAxisAndInflatesCovariance) {
  const auto world = dfs_test::corridorWorld();
  dfs_test::SensorModel s;
  s.noise = 0.005;
  s.max_range = 50;
  // Prediction says 0.5 m along x, truth moved 0.8 m: along the corridor nothing can tell.
  const Pose3 T0 = dfs_test::makePose(0.0, 0.0, 0.0, 0.0);
  const Pose3 T1 = dfs_test::makePose(0.8, 0.1, 0.02, 0.03);
  LidarOdometryOptions o = vlp16();
  o.deskew = false;  // the simulated sweeps are taken at rest; the prediction is a jump between them
  LidarOdometry odo(o);
  ASSERT_TRUE(odo.process(dfs_test::simulateSweep(world, s, dfs_test::staticPose(T0), 1.0)).map_initialised);
  s.seed = 7;
  Pose3 pred = T0.inverse() * T1;
  pred.translation().x() -= 0.3;
  const LidarResult r = odo.process(dfs_test::simulateSweep(world, s, dfs_test::staticPose(T1), 1.1), nullptr, &pred);
  ASSERT_TRUE(r.valid) << r.reason;
  const auto& q = r.measurement.quality;
  const double angle = std::acos(std::min(1.0, std::abs(q.degenerate_direction.dot(Vec3::UnitX())))) * 180 / M_PI;
  std::printf("corridor: degeneracy %.3f dir (%.3f %.3f %.3f) angle %.2f deg, cov diag %.3g %.3g %.3g, "
              "eig %.3g %.3g .. %.3g, x %.4f (pred %.4f)\n",
              q.degeneracy, q.degenerate_direction.x(), q.degenerate_direction.y(), q.degenerate_direction.z(),
              angle, r.measurement.covariance(0, 0), r.measurement.covariance(1, 1), r.measurement.covariance(2, 2),
              q.hessian_eigenvalues[0], q.hessian_eigenvalues[1], q.hessian_eigenvalues[5],
              r.measurement.pose.translation().x(), pred.translation().x());
  std::printf("corridor: rms %.4f inl %.3f edges %d planes %d it %d y %.4f\n", q.residual_rms, q.inlier_ratio,
              r.registration.edge_correspondences, r.registration.plane_correspondences, r.registration.iterations,
              r.measurement.pose.translation().y());
  EXPECT_GT(q.degeneracy, 0.9);
  EXPECT_LT(angle, 20.0);
  EXPECT_GT(r.measurement.covariance(0, 0), 1.0);  // >= 1 m^2 along the corridor
  EXPECT_GT(r.measurement.covariance(0, 0), 100.0 * r.measurement.covariance(1, 1));
  const Vec3 d = q.degenerate_direction;
  const double var_along = d.dot(r.measurement.covariance.topLeftCorner<3, 3>() * d);
  EXPECT_GT(var_along, 0.5 * o.registration.degeneracy.degenerate_variance);
  // The solution did not wander along x: it kept the prediction there ...
  EXPECT_NEAR(r.measurement.pose.translation().x(), pred.translation().x(), 0.02);
  // ... and recovered the constrained directions.
  EXPECT_NEAR(r.measurement.pose.translation().y(), 0.1, 0.01);
  EXPECT_NEAR(r.measurement.pose.translation().z(), 0.02, 0.01);
  EXPECT_NEAR(logSO3(r.measurement.pose.linear()).z(), 0.03, 0.002);
}

TEST(LidarDegeneracy, HandMadeHessian) {
  DegeneracyOptions o;
  Mat6 H = Mat6::Identity() * 1000.0;
  H(0, 0) = 1e-6;  // x unconstrained
  const DegeneracyAnalysis a = analyseHessian(H, 1.0, o);
  EXPECT_EQ(a.degenerate_count, 1);
  EXPECT_DOUBLE_EQ(a.degeneracy, 1.0);
  EXPECT_NEAR(std::abs(a.degenerate_direction.x()), 1.0, 1e-9);
  const Mat6 C = covarianceFromHessian(a, 0.02, o);
  // k_t sigma^2 H^-1 (the degenerate direction clamped before the scale) plus the floor per
  // axis; k_r on the rotation.
  const double ft = o.floor_translation_sigma * o.floor_translation_sigma;
  const double fr = o.floor_rotation_sigma * o.floor_rotation_sigma;
  const double kt = o.variance_scale_translation, kr = o.variance_scale_rotation;
  EXPECT_GT(kt, 1.0);
  EXPECT_GT(kr, 1.0);
  EXPECT_NEAR(C(0, 0), kt * o.degenerate_variance + ft, 1e-6);
  EXPECT_NEAR(C(1, 1), kt * 0.02 * 0.02 / 1000.0 + ft, 1e-12);
  EXPECT_NEAR(C(4, 4), kr * 0.02 * 0.02 / 1000.0 + fr, 1e-12);
  DegeneracyOptions no_floor = o;
  no_floor.floor_translation_sigma = no_floor.floor_rotation_sigma = 0.0;
  no_floor.variance_scale_translation = no_floor.variance_scale_rotation = 1.0;
  EXPECT_NEAR(covarianceFromHessian(a, 0.02, no_floor)(1, 1), 0.02 * 0.02 / 1000.0, 1e-12);
  DegeneracyOptions bad_scale = o;
  bad_scale.variance_scale_rotation = 0.5;
  EXPECT_NE(bad_scale.validate(), "");
  bad_scale.variance_scale_rotation = std::numeric_limits<double>::infinity();
  EXPECT_NE(bad_scale.validate(), "");
  Vec6 d = Vec6::Ones();
  const Vec6 p = a.projector * d;
  EXPECT_NEAR(p(0), 0.0, 1e-12);
  EXPECT_NEAR(p(1), 1.0, 1e-12);
  // Well conditioned: no degeneracy, no direction, projector identity.
  const DegeneracyAnalysis b = analyseHessian(Mat6::Identity() * 50.0, 5.0, o);
  EXPECT_EQ(b.degenerate_count, 0);
  EXPECT_DOUBLE_EQ(b.degeneracy, 0.0);
  EXPECT_EQ(b.degenerate_direction, Vec3::Zero());
  EXPECT_TRUE(b.projector.isApprox(Mat6::Identity()));
  // Non-finite Hessian: everything degenerate, huge covariance, no crash.
  Mat6 bad = Mat6::Identity();
  bad(2, 2) = std::numeric_limits<double>::quiet_NaN();
  const DegeneracyAnalysis c = analyseHessian(bad, 1.0, o);
  EXPECT_EQ(c.degenerate_count, 6);
  EXPECT_TRUE(covarianceFromHessian(c, 0.1, o).allFinite());
}

// A partially degenerate direction (ratio between degenerate_ratio and well_ratio) keeps its
// information but its variance grows continuously with (well_ratio / ratio)^exponent: 1 at
// well_ratio, monotone as the ratio falls, the other axes untouched.
TEST(LidarDegeneracy, PartialDegeneracyVarianceGrowsContinuously) {
  DegeneracyOptions o;
  o.floor_translation_sigma = o.floor_rotation_sigma = 0.0;
  o.variance_scale_translation = o.variance_scale_rotation = 1.0;
  ASSERT_GT(o.partial_variance_exponent, 0.0);
  auto varX = [&](double ratio, const DegeneracyOptions& opt, double* var_y) {
    Mat6 H = Mat6::Identity() * 1000.0;
    H(0, 0) = ratio * 1000.0;
    const DegeneracyAnalysis a = analyseHessian(H, 1.0, opt);
    const Mat6 C = covarianceFromHessian(a, 0.02, opt);
    if (var_y != nullptr) *var_y = C(1, 1);
    return C(0, 0);
  };
  const double s2 = 0.02 * 0.02;
  double var_y = 0.0;
  // At and above well_ratio: plain sigma^2 / lambda.
  EXPECT_NEAR(varX(o.well_ratio, o, &var_y), s2 / (o.well_ratio * 1000.0), 1e-12);
  EXPECT_NEAR(var_y, s2 / 1000.0, 1e-15);
  EXPECT_NEAR(varX(0.5, o, nullptr), s2 / 500.0, 1e-12);
  // Between: the factor (well / ratio)^p on top of sigma^2 / lambda.
  const double r = std::sqrt(o.well_ratio * o.degenerate_ratio);
  EXPECT_NEAR(varX(r, o, &var_y) / (s2 / (r * 1000.0)), std::pow(o.well_ratio / r, o.partial_variance_exponent), 1e-6);
  EXPECT_NEAR(var_y, s2 / 1000.0, 1e-15);
  double prev = varX(o.well_ratio, o, nullptr);
  for (double q = o.well_ratio * 0.9; q > o.degenerate_ratio * 1.01; q *= 0.9) {
    const double v = varX(q, o, nullptr);
    EXPECT_GT(v, prev * 1.1) << "ratio " << q;
    prev = v;
  }
  // Exponent 0: the previous behaviour (no growth); negative: invalid.
  DegeneracyOptions off = o;
  off.partial_variance_exponent = 0.0;
  EXPECT_NEAR(varX(r, off, nullptr), s2 / (r * 1000.0), 1e-12);
  off.partial_variance_exponent = -1.0;
  EXPECT_NE(off.validate(), "");
}

TEST(LidarRegistration, SmallGicpRealPairFromIdentity) {
  DFS_REQUIRE_DATA("small_gicp");
  pcl::PointCloud<pcl::PointXYZ> src_xyz, tgt_xyz;
  ASSERT_EQ(pcl::io::loadPLYFile(dfs_test::dataPath("small_gicp/source.ply"), src_xyz), 0);
  ASSERT_EQ(pcl::io::loadPLYFile(dfs_test::dataPath("small_gicp/target.ply"), tgt_xyz), 0);
  auto toI = [](const pcl::PointCloud<pcl::PointXYZ>& in) {
    Cloud c;
    for (const auto& p : in) {
      const double r = p.getVector3fMap().norm();
      if (!std::isfinite(r) || r < 1.0) continue;  // range-0 returns of the sensor
      PointT q;
      q.x = p.x; q.y = p.y; q.z = p.z; q.intensity = 0;
      c.push_back(q);
    }
    return c;
  };
  const Cloud src = toI(src_xyz), tgt = toI(tgt_xyz);
  std::ifstream f(dfs_test::dataPath("small_gicp/T_target_source.txt"));
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) f >> M(i / 4, i % 4);
  Pose3 truth(M);
  RegistrationOptions o;
  o.max_iterations = 20;
  o.max_correspondence_distance = 1.5;
  const RegistrationResult r = registerClouds(src, tgt, Pose3::Identity(), o, 0.3, 0.2);
  ASSERT_TRUE(r.ok) << r.reason;
  const Pose3 err = truth.inverse() * r.T_target_source;
  std::printf("small_gicp: err %.4f m %.4f deg, corr %d, it %d, inl %.3f rms %.4f\n", err.translation().norm(),
              rotDeg(err), r.plane_correspondences, r.iterations, r.inlier_ratio, r.residual_rms);
  EXPECT_LT(err.translation().norm(), 0.02);
  EXPECT_LT(rotDeg(err), 0.2);
}

TEST(LidarRegistration, KittiConsecutiveConsistency) {
  DFS_REQUIRE_DATA("kitti_hdl64_scans");
  std::vector<LidarSweep> sw(6);
  for (int i = 0; i < 6; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "kitti_hdl64_scans/%06d.bin", i);
    ASSERT_TRUE(dfs_test::readKittiBin(dfs_test::dataPath(name), &sw[i], 0.1 * i));
  }
  const LidarOdometryOptions o = kittiOptions();
  for (int i = 0; i + 2 < 6; ++i) {
    const RegistrationResult a = registerSweeps(sw[i + 1], sw[i], Pose3::Identity(), o);
    const RegistrationResult b = registerSweeps(sw[i + 2], sw[i + 1], Pose3::Identity(), o);
    const RegistrationResult c = registerSweeps(sw[i + 2], sw[i], Pose3::Identity(), o);
    ASSERT_TRUE(a.ok && b.ok && c.ok) << a.reason << b.reason << c.reason;
    const Pose3 comp = a.T_target_source * b.T_target_source;
    const Pose3 d = comp.inverse() * c.T_target_source;
    std::printf("kitti %d->%d->%d: |t12| %.3f |t23| %.3f |t13| %.3f, diff %.4f m %.4f deg, degeneracy %.2f %.2f %.2f\n",
                i, i + 1, i + 2, a.T_target_source.translation().norm(), b.T_target_source.translation().norm(),
                c.T_target_source.translation().norm(), d.translation().norm(), rotDeg(d), a.analysis.degeneracy,
                b.analysis.degeneracy, c.analysis.degeneracy);
    EXPECT_LT(d.translation().norm(), 0.05);
    EXPECT_GT(a.T_target_source.translation().norm(), 0.3);  // the car really moved
  }
}
