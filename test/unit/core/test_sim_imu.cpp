// IMU simulator and trajectory: exact derivatives, strapdown consistency, noise scaling.
#include "dynamic_fusion_slam/core/sim/imu_simulator.h"
#include "dynamic_fusion_slam/core/sim/sim_trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;

namespace {

TrajectoryOptions handheld() {
  TrajectoryOptions o;
  o.profile = TrajectoryProfile::Handheld;
  o.shape = TrajectoryShape::Loop;
  o.speed = 1.2;
  o.radius_x = 10.0;
  o.radius_y = 6.0;
  o.height = 1.4;
  return o;
}

/// RK4 strapdown in the world frame: q' = 0.5 q (0, w), v' = R f + g, p' = v.
void integrate(const std::vector<ImuSample>& s, Eigen::Quaterniond& q, Vec3& v, Vec3& p,
               std::vector<Pose3>* poses) {
  const Vec3 g(0, 0, -kGravity);
  auto deriv = [&](const Eigen::Quaterniond& qq, const Vec3& vv, const Vec3& w, const Vec3& f,
                   Eigen::Vector4d& dq, Vec3& dv, Vec3& dp) {
    const Eigen::Quaterniond wq(0, w.x(), w.y(), w.z());
    dq = 0.5 * (qq * wq).coeffs();
    dv = qq.normalized().toRotationMatrix() * f + g;
    dp = vv;
  };
  auto add = [](const Eigen::Quaterniond& qq, const Eigen::Vector4d& dq, double h) {
    Eigen::Quaterniond out;
    out.coeffs() = qq.coeffs() + h * dq;
    return out;
  };
  // Cubic (4-point) interpolation of the samples to the interval midpoints.
  auto mid = [&](std::size_t k, bool gyro) {
    auto at = [&](long i) {
      i = std::max(0L, std::min(static_cast<long>(s.size()) - 1, i));
      return gyro ? s[i].gyro : s[i].accel;
    };
    const long i = static_cast<long>(k);
    return Vec3((-at(i - 1) + 9.0 * at(i) + 9.0 * at(i + 1) - at(i + 2)) / 16.0);
  };
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    const double h = s[k + 1].t - s[k].t;
    const Vec3 w0 = s[k].gyro, w1 = s[k + 1].gyro, wm = mid(k, true);
    const Vec3 f0 = s[k].accel, f1 = s[k + 1].accel, fm = mid(k, false);
    Eigen::Vector4d k1q, k2q, k3q, k4q;
    Vec3 k1v, k2v, k3v, k4v, k1p, k2p, k3p, k4p;
    deriv(q, v, w0, f0, k1q, k1v, k1p);
    deriv(add(q, k1q, h / 2), v + h / 2 * k1v, wm, fm, k2q, k2v, k2p);
    deriv(add(q, k2q, h / 2), v + h / 2 * k2v, wm, fm, k3q, k3v, k3p);
    deriv(add(q, k3q, h), v + h * k3v, w1, f1, k4q, k4v, k4p);
    q.coeffs() += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    q.normalize();
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    p += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
    if (poses != nullptr) {
      Pose3 T = Pose3::Identity();
      T.linear() = q.toRotationMatrix();
      T.translation() = p;
      poses->push_back(T);
    }
  }
}

void checkStrapdown(const TrajectoryOptions& to, const GroundSurface& ground, const Pose3& T_base_imu) {
  SimTrajectory traj(to, ground, 5);
  const double rate = 200.0, T = 10.0;
  std::vector<ImuSample> samples;
  for (int k = 0; k <= static_cast<int>(T * rate); ++k) samples.push_back(ImuSimulator::ideal(traj.state(k / rate), T_base_imu));
  // True initial state of the IMU frame.
  const TrajectoryState s0 = traj.state(0.0);
  const Pose3 T_w_i0 = s0.T_world_base * T_base_imu;
  Eigen::Quaterniond q(T_w_i0.linear());
  Vec3 p = T_w_i0.translation();
  Vec3 v = s0.velocity + s0.T_world_base.linear() * s0.angular_velocity.cross(T_base_imu.translation());
  integrate(samples, q, v, p, nullptr);
  const Pose3 T_true = traj.state(T).T_world_base * T_base_imu;
  const double pos_err = (p - T_true.translation()).norm();
  const double rot_err = Eigen::AngleAxisd(T_true.linear().transpose() * q.toRotationMatrix()).angle() * 180.0 / M_PI;
  ::testing::Test::RecordProperty("position_error_m", std::to_string(pos_err));
  ::testing::Test::RecordProperty("rotation_error_deg", std::to_string(rot_err));
  std::printf("strapdown after 10 s: position error %.3g m, rotation error %.3g deg\n", pos_err, rot_err);
  EXPECT_LT(pos_err, 0.005) << "position error after 10 s [m]";
  EXPECT_LT(rot_err, 0.05) << "rotation error after 10 s [deg]";
  // The path itself moved a lot (so the test is not trivial).
  EXPECT_GT((T_true.translation() - T_w_i0.translation()).norm(), 3.0);
}

}  // namespace

TEST(SimImu, NoiselessImuIntegratesToTrajectoryHandheldWithLeverArm) {
  Pose3 T_bi = Pose3::Identity();
  T_bi.linear() = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  T_bi.translation() = Vec3(0.1, -0.05, 0.2);
  checkStrapdown(handheld(), GroundSurface(), T_bi);
}

TEST(SimImu, NoiselessImuIntegratesToTrajectoryGroundOnRollingTerrain) {
  TrajectoryOptions o;
  o.profile = TrajectoryProfile::Ground;
  o.radius_x = 15.0;
  o.radius_y = 9.0;
  checkStrapdown(o, GroundSurface::rolling(0.6, 3), Pose3::Identity());
}

TEST(SimImu, AtRestLikeSpecificForceIsGravityUp) {
  // A state at rest: f = +g on the up axis, zero gyro (REP-145).
  TrajectoryState s;
  const ImuSample m = ImuSimulator::ideal(s, Pose3::Identity());
  EXPECT_NEAR(m.accel.z(), kGravity, 1e-12);
  EXPECT_NEAR(m.accel.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(m.gyro.norm(), 0.0, 1e-12);
  // Rolled by 90 degrees about x: gravity appears on body -y... i.e. f = R^T (0,0,g).
  s.T_world_base.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  const ImuSample r = ImuSimulator::ideal(s, Pose3::Identity());
  EXPECT_NEAR(r.accel.y(), kGravity, 1e-9);
}

TEST(SimImu, TrajectoryDerivativesMatchFiniteDifferences) {
  for (TrajectoryProfile prof : {TrajectoryProfile::Ground, TrajectoryProfile::Handheld}) {
    TrajectoryOptions o = handheld();
    o.profile = prof;
    SimTrajectory traj(o, GroundSurface::rolling(0.5, 9), 17);
    const double h = 1e-5;
    for (double t : {0.0, 3.3, 17.9, 41.0}) {
      const TrajectoryState a = traj.state(t - h), b = traj.state(t + h), s = traj.state(t);
      const Vec3 v_fd = (b.T_world_base.translation() - a.T_world_base.translation()) / (2 * h);
      EXPECT_LT((v_fd - s.velocity).norm(), 1e-6);
      EXPECT_LT(((b.velocity - a.velocity) / (2 * h) - s.acceleration).norm(), 1e-5);
      const Mat3 dR = a.T_world_base.linear().transpose() * b.T_world_base.linear();
      const Eigen::AngleAxisd aa(dR);
      EXPECT_LT((aa.angle() * aa.axis() / (2 * h) - s.angular_velocity).norm(), 1e-5);
      EXPECT_LT(((b.angular_velocity - a.angular_velocity) / (2 * h) - s.angular_acceleration).norm(), 1e-4);
    }
  }
}

TEST(SimImu, GroundProfileFollowsGroundAndLoopCloses) {
  TrajectoryOptions o;
  o.profile = TrajectoryProfile::Ground;
  o.height = 0.3;
  const GroundSurface ground = GroundSurface::rolling(0.6, 4);
  SimTrajectory traj(o, ground, 2);
  for (double t = 0.0; t < 60.0; t += 1.7) {
    const Vec3 p = traj.state(t).T_world_base.translation();
    EXPECT_NEAR(p.z() - ground.height(p.x(), p.y()), 0.3, 0.004);
    // Heading follows velocity (non-holonomic): body y velocity ~ 0.
    const TrajectoryState s = traj.state(t);
    const Vec3 vb = s.T_world_base.linear().transpose() * s.velocity;
    EXPECT_LT(std::abs(vb.y()), 0.03 * vb.norm() + 1e-3);
  }
  const double P = traj.period();
  // The horizontal path closes exactly after one period (the small z bounce is not periodic).
  EXPECT_LT((traj.state(P).T_world_base.translation() - traj.state(0).T_world_base.translation()).head<2>().norm(),
            1e-6);
}

TEST(SimImu, NoiseAndBiasWalkAreScaledByRate) {
  ImuOptions o;
  o.rate = 400.0;
  o.gyro_noise_density = 0.005;
  o.accel_noise_density = 0.05;
  o.gyro_bias_walk = 1e-3;
  o.accel_bias_walk = 1e-2;
  ImuSimulator imu(o, Pose3::Identity(), 42);
  TrajectoryState s;
  const ImuSample ideal = ImuSimulator::ideal(s, Pose3::Identity());
  const int n = 20000;
  double sg = 0, sa = 0, sbg = 0, sba = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3 bg = imu.gyroBias(), ba = imu.accelBias();
    const ImuSample m = imu.sample(s);
    sg += (m.gyro - ideal.gyro - bg).squaredNorm();
    sa += (m.accel - ideal.accel - ba).squaredNorm();
    sbg += (imu.gyroBias() - bg).squaredNorm();
    sba += (imu.accelBias() - ba).squaredNorm();
  }
  const double sd_g = std::sqrt(sg / (3.0 * n)), sd_a = std::sqrt(sa / (3.0 * n));
  EXPECT_NEAR(sd_g, 0.005 * std::sqrt(400.0), 0.03 * 0.1);
  EXPECT_NEAR(sd_a, 0.05 * std::sqrt(400.0), 0.03 * 1.0);
  EXPECT_NEAR(std::sqrt(sbg / (3.0 * n)), 1e-3 / std::sqrt(400.0), 0.03 * 5e-5);
  EXPECT_NEAR(std::sqrt(sba / (3.0 * n)), 1e-2 / std::sqrt(400.0), 0.03 * 5e-4);
}

TEST(SimImu, NonFiniteTimeDoesNotCrash) {
  SimTrajectory traj(handheld(), GroundSurface(), 1);
  const TrajectoryState s = traj.state(std::nan(""));
  EXPECT_FALSE(s.T_world_base.translation().allFinite());
  EXPECT_TRUE(traj.samplePositions(5.0, 1.0, 0.1).empty());
  EXPECT_TRUE(traj.samplePositions(0.0, 1.0, std::nan("")).empty());
}
