// toBodyFrame: a LiDAR-frame relative motion re-expressed in base_link with T_base_lidar
// equals the body motion computed from the true body poses; the covariance follows the
// adjoint (checked against sampled perturbations by Monte Carlo and by hand for a pure
// translation offset); absolute poses, invalid measurements and the degenerate direction.
#include "dynamic_fusion_slam/core/lidar/body_frame.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

using namespace dynamic_fusion_slam::core;
namespace l = dynamic_fusion_slam::core::lidar;

namespace {

Pose3 pose(double x, double y, double z, double rx, double ry, double rz) {
  Pose3 T = Pose3::Identity();
  T.linear() = (Eigen::AngleAxisd(rz, Vec3::UnitZ()) * Eigen::AngleAxisd(ry, Vec3::UnitY()) *
                Eigen::AngleAxisd(rx, Vec3::UnitX())).toRotationMatrix();
  T.translation() = Vec3(x, y, z);
  return T;
}

Pose3 expRight(const Vec6& d) {
  Pose3 T = Pose3::Identity();
  const double a = d.tail<3>().norm();
  if (a > 0) T.linear() = Eigen::AngleAxisd(a, d.tail<3>() / a).toRotationMatrix();
  T.translation() = d.head<3>();
  return T;
}

Vec6 logPose(const Pose3& T) {
  Vec6 v;
  v.head<3>() = T.translation();
  const Eigen::AngleAxisd aa(T.linear());
  v.tail<3>() = aa.angle() * aa.axis();
  return v;
}

TEST(LidarBodyFrame, RelativeMotionMatchesTheBodyMotion) {
  const Pose3 T_bl = pose(0.1, -0.05, 0.4, 0.02, -0.01, 1.57);
  const Pose3 T_wb0 = pose(1, 2, 0.3, 0.0, 0.0, 0.3);
  const Pose3 T_wb1 = pose(1.4, 2.2, 0.31, 0.01, 0.0, 0.45);
  SensorMeasurement m;
  m.kind = SensorKind::Lidar;
  m.pose = (T_wb0 * T_bl).inverse() * (T_wb1 * T_bl);  // T_l0_l1
  m.covariance = Mat6::Identity() * 1e-4;
  m.quality.degenerate_direction = Vec3::UnitX();
  m.t_start = 1.0;
  m.t_end = 1.1;
  const SensorMeasurement b = l::toBodyFrame(m, T_bl);
  const Pose3 expected = T_wb0.inverse() * T_wb1;
  EXPECT_LT((b.pose.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(b.t_start, 1.0);
  EXPECT_EQ(b.t_end, 1.1);
  EXPECT_EQ(b.kind, SensorKind::Lidar);
  // LiDAR x is body y (yaw 90 deg).
  EXPECT_NEAR(b.quality.degenerate_direction.y(), 1.0, 1e-3);
  // Symmetric positive definite.
  EXPECT_LT((b.covariance - b.covariance.transpose()).cwiseAbs().maxCoeff(), 1e-18);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(b.covariance).eigenvalues().minCoeff(), 0.0);
}

TEST(LidarBodyFrame, CovarianceByHandForAnOffsetSensor) {
  // Sensor 1 m ahead on x, no rotation: a yaw uncertainty of the sensor becomes lateral
  // (y) uncertainty of the body, correlated with the yaw: Ad = [[I, [t]x], [0, I]].
  Pose3 T_bl = Pose3::Identity();
  T_bl.translation() = Vec3(1.0, 0.0, 0.0);
  Mat6 c = Mat6::Zero();
  c(5, 5) = 0.01;  // rz
  const Mat6 cb = l::covarianceToBody(c, T_bl);
  // [t]x * e_z = (0*1 - 0, ..): [t]x = [[0,0,0],[0,0,-1],[0,1,0]] for t = (1,0,0): col z = (0,-1,0).
  EXPECT_NEAR(cb(1, 1), 0.01, 1e-15);
  EXPECT_NEAR(cb(1, 5), -0.01, 1e-15);
  EXPECT_NEAR(cb(5, 5), 0.01, 1e-15);
  EXPECT_NEAR(cb(0, 0), 0.0, 1e-15);
}

TEST(LidarBodyFrame, CovarianceMatchesMonteCarlo) {
  const Pose3 T_bl = pose(0.3, 0.1, 0.5, 0.1, -0.2, 0.7);
  const Pose3 T_l = pose(0.5, 0.02, 0.0, 0.0, 0.0, 0.05);
  Mat6 L = Mat6::Zero();
  L.diagonal() << 0.02, 0.01, 0.005, 0.002, 0.003, 0.004;
  L(1, 0) = 0.004;
  const Mat6 C = L * L.transpose();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  const Pose3 T_b = T_bl * T_l * T_bl.inverse();
  Mat6 S = Mat6::Zero();
  const int n = 40000;
  for (int k = 0; k < n; ++k) {
    Vec6 z;
    for (int i = 0; i < 6; ++i) z(i) = N(rng);
    const Pose3 Tl = T_l * expRight(L * z);
    const Vec6 e = logPose(T_b.inverse() * (T_bl * Tl * T_bl.inverse()));
    S += e * e.transpose();
  }
  S /= n;
  const Mat6 A = l::covarianceToBody(C, T_bl);
  EXPECT_LT((S - A).cwiseAbs().maxCoeff(), 0.05 * A.cwiseAbs().maxCoeff());
}

TEST(LidarBodyFrame, AbsoluteAndInvalidMeasurements) {
  const Pose3 T_bl = pose(0.0, 0.0, 0.4, 0.0, 0.0, 0.2);
  SensorMeasurement m;
  m.absolute = true;
  m.pose = pose(3, 4, 0.4, 0, 0, 1.0);  // T_map_lidar
  const SensorMeasurement b = l::toBodyFrame(m, T_bl);
  EXPECT_LT(((b.pose * T_bl).matrix() - m.pose.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  SensorMeasurement bad;
  bad.valid = false;
  bad.pose.translation() = Vec3(std::nan(""), 0, 0);
  const SensorMeasurement bb = l::toBodyFrame(bad, T_bl);
  EXPECT_FALSE(bb.valid);
  EXPECT_TRUE(std::isnan(bb.pose.translation().x()));  // untouched, never "repaired"
  // Identity extrinsic: unchanged.
  SensorMeasurement r;
  r.pose = pose(0.1, 0.2, 0.0, 0.0, 0.0, 0.1);
  r.covariance = Mat6::Identity() * 2.0;
  const SensorMeasurement ri = l::toBodyFrame(r, Pose3::Identity());
  EXPECT_LT((ri.pose.matrix() - r.pose.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((ri.covariance - r.covariance).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
