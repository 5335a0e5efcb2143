// Covariance honesty of the LiDAR front-end on the simulator (no faults, camera and wheels
// off, 15 s) through LidarOdometry with the IMU for deskew. Every valid relative measurement
// T_{lidar(t_start)}_{lidar(t_end)} is compared with the exact simulated truth
// (SimTrajectory::pose, LiDAR frame via the rig's extrinsic): error E = Z^-1 T_true as
// (translation, rotation vector) in the LiDAR frame at t_end, the right perturbation the
// covariance is stated in (types.h). Printed: median and RMS error, the stated sigma, the NEES
// per dof of the stated covariance and of sigma^2 H^-1 alone (the variance_scale that gives
// NEES/dof = 1), per axis, plus two diagnostics:
//  - stamps: the truth evaluated with both ends shifted by -100..+50 ms; a stamp convention
//    mismatch would show as a mean error and an RMS minimum away from 0;
//  - lag: the error regressed on the change of the true motion from the previous interval
//    (the constant-velocity deskew makes each measurement follow the previous motion).
// indoor_hall calibrates DegeneracyOptions::variance_scale; outdoor_park (handheld, another
// world, another speed) checks it on data it was not fitted to.
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"
#include "dynamic_fusion_slam/core/pipeline/sim_lidar.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include "test_lidar_sim_sink.h"
#include "test_step_error.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
namespace l = dynamic_fusion_slam::core::lidar;

namespace {

using Meas = SensorMeasurement;

using dynamic_fusion_slam::test::median;
using dynamic_fusion_slam::test::stepError;

struct Consistency {
  int n = 0;
  double median_trans = 0, rms_trans = 0, rms_rot_deg = 0, stated_sigma = 0;
  double nees_stated = 0, nees_median = 0, nees_raw = 0;
  Vec6 nees_axis = Vec6::Zero();  ///< per axis, mean e_i^2 / C_ii of the stated covariance
  Vec6 mean_error = Vec6::Zero();
  double lag = 0.0;               ///< regression of the error on the change of the true motion
  double lag_rms_after = 0.0;     ///< [m] RMS error with the lag part removed
  double consecutive = 0.0;       ///< correlation of consecutive translation errors
};

/// Runs @p scenario for @p duration [s] and evaluates it with the truth shifted by each of
/// @p shifts [s] (the first result is unshifted).
std::vector<Consistency> run(const std::string& scenario, double duration, const std::vector<double>& shifts,
                             l::DegeneracyOptions* dopt_out, int* sweeps, bool imu_velocity_guess = false) {
  sim::ScenarioOptions so = sim::loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/" + scenario + ".yaml");
  so.duration = duration;
  so.camera.enabled = false;
  so.wheel.enabled = false;
  so.faults.clear();
  sim::Simulator simulator(so);
  l::LidarOdometryOptions opt = simLidarOptions(so.lidar);
  opt.imu_velocity_guess = imu_velocity_guess;
  opt.R_lidar_imu = simulator.rig().T_base_lidar.linear().transpose() * simulator.rig().T_base_imu.linear();
  l::LidarOdometry lo(opt);
  dfs_test::LidarSimSink sink(lo);
  simulator.run(sink);
  *sweeps = sink.sweeps;
  const l::DegeneracyOptions& dopt = opt.registration.degeneracy;
  *dopt_out = dopt;
  const Pose3 T_bl = simulator.rig().T_base_lidar;
  auto truthOf = [&](const Meas& m, double shift) {
    return (simulator.trajectory().pose(m.t_start + shift) * T_bl).inverse() *
           (simulator.trajectory().pose(m.t_end + shift) * T_bl);
  };
  Mat6 floor = Mat6::Zero();
  floor.topLeftCorner<3, 3>() = Mat3::Identity() * dopt.floor_translation_sigma * dopt.floor_translation_sigma;
  floor.bottomRightCorner<3, 3>() = Mat3::Identity() * dopt.floor_rotation_sigma * dopt.floor_rotation_sigma;
  std::vector<Consistency> out;
  for (double shift : shifts) {
    Consistency c;
    const auto& meas = sink.measurements;
    c.n = static_cast<int>(meas.size());
    if (c.n == 0) {
      out.push_back(c);
      continue;
    }
    std::vector<double> et, nees;
    double sq_t = 0, sq_r = 0, st = 0, nr = 0;
    for (const Meas& m : meas) {
      const Vec6 e = stepError(m.pose, truthOf(m, shift));
      et.push_back(e.head<3>().norm());
      sq_t += e.head<3>().squaredNorm();
      sq_r += e.tail<3>().squaredNorm();
      st += m.covariance.topLeftCorner<3, 3>().trace();
      nees.push_back(e.dot(m.covariance.ldlt().solve(e)) / 6.0);
      // sigma^2 H^-1 alone: the floor removed, the scales undone.
      Vec6 k;
      k << dopt.variance_scale_translation, dopt.variance_scale_translation, dopt.variance_scale_translation,
          dopt.variance_scale_rotation, dopt.variance_scale_rotation, dopt.variance_scale_rotation;
      const Vec6 ki = k.cwiseSqrt().cwiseInverse();
      const Mat6 raw = ki.asDiagonal() * (m.covariance - floor) * ki.asDiagonal();
      nr += e.dot(raw.ldlt().solve(e));
      for (int i = 0; i < 6; ++i) c.nees_axis(i) += e(i) * e(i) / m.covariance(i, i);
      c.mean_error += e;
    }
    c.median_trans = median(et);
    c.rms_trans = std::sqrt(sq_t / c.n);
    c.rms_rot_deg = std::sqrt(sq_r / c.n) * 180.0 / M_PI;
    c.stated_sigma = std::sqrt(st / c.n);
    double ns = 0;
    for (double v : nees) ns += v;
    c.nees_stated = ns / c.n;
    c.nees_median = median(nees);
    c.nees_raw = nr / (6.0 * c.n);
    c.nees_axis /= c.n;
    c.mean_error /= c.n;
    double num = 0, den = 0, ee = 0, c01 = 0, c00 = 0;
    for (std::size_t k = 1; k < meas.size(); ++k) {
      const Pose3 tk = truthOf(meas[k], shift), tp = truthOf(meas[k - 1], shift);
      const Vec3 d = tk.translation() - tp.translation();
      const Vec3 e = stepError(meas[k].pose, tk).head<3>();
      const Vec3 e0 = stepError(meas[k - 1].pose, tp).head<3>();
      num += e.dot(d);
      den += d.squaredNorm();
      ee += e.squaredNorm();
      c01 += e0.dot(e);
      c00 += e0.squaredNorm();
    }
    c.lag = num / std::max(den, 1e-12);
    c.lag_rms_after = std::sqrt(std::max(0.0, ee - c.lag * num) / std::max<std::size_t>(1, meas.size() - 1));
    c.consecutive = c01 / std::max(c00, 1e-12);
    out.push_back(c);
  }
  return out;
}

void print(const char* name, const Consistency& c, const l::DegeneracyOptions& d) {
  std::printf("%s: %d measurements, error median %.4f m, rms %.4f m %.3f deg, mean (%.4f %.4f %.4f) m; "
              "stated sigma %.4f m (variance scales %.0f / %.0f, floor %.4f m %.5f rad)\n"
              "  NEES/dof stated: mean %.2f, median %.2f; per axis x %.2f y %.2f z %.2f rx %.2f ry %.2f rz %.2f; "
              "without the variance scales and the floor %.1f\n"
              "  lag on the change of true motion %.2f (rms %.4f m without it); consecutive error correlation %.2f\n",
              name, c.n, c.median_trans, c.rms_trans, c.rms_rot_deg, c.mean_error(0), c.mean_error(1),
              c.mean_error(2), c.stated_sigma, d.variance_scale_translation, d.variance_scale_rotation, d.floor_translation_sigma, d.floor_rotation_sigma,
              c.nees_stated, c.nees_median, c.nees_axis(0), c.nees_axis(1), c.nees_axis(2), c.nees_axis(3),
              c.nees_axis(4), c.nees_axis(5), c.nees_raw, c.lag, c.lag_rms_after, c.consecutive);
}

TEST(LidarSimConsistency, IndoorHallStampsAndCovariance) {
  const std::vector<double> shifts = {0.0, -0.1, -0.05, -0.02, -0.01, 0.01, 0.02, 0.05};
  l::DegeneracyOptions d;
  int sweeps = 0;
  const std::vector<Consistency> r = run("indoor_hall", 15.0, shifts, &d, &sweeps);
  ASSERT_GE(sweeps, 140);
  const Consistency& c = r[0];
  ASSERT_GE(c.n, sweeps - 3);
  print("indoor_hall", c, d);
  for (std::size_t i = 1; i < r.size(); ++i) {
    std::printf("  truth shifted by %+.3f s: rms %.4f m\n", shifts[i], r[i].rms_trans);
  }
  // No stamp convention mismatch: no mean error (a time offset would show as a bias along the
  // motion of ~speed * offset) and a later truth is worse. An EARLIER truth fits somewhat
  // better: that is the constant-velocity deskew lag (printed), not a stamp offset.
  EXPECT_LT(c.mean_error.head<3>().norm(), 0.001);
  EXPECT_GT(r[7].rms_trans, c.rms_trans);
  EXPECT_LT(c.median_trans, 0.01);
  EXPECT_LT(c.rms_rot_deg, 0.2);
  // Honest covariance: NEES per dof near 1 (mean and median), no axis far off.
  EXPECT_GT(c.nees_stated, 0.6);
  EXPECT_LT(c.nees_stated, 1.6);
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(c.nees_axis(i), 0.2) << "axis " << i;
    EXPECT_LT(c.nees_axis(i), 3.0) << "axis " << i;
  }
  // Without the scale the Hessian alone is far too confident (why variance_scale exists).
  EXPECT_GT(c.nees_raw, 10.0);
}

TEST(LidarSimConsistency, OutdoorParkCovarianceNotFittedToIt) {
  l::DegeneracyOptions d;
  int sweeps = 0;
  const std::vector<Consistency> r = run("outdoor_park", 15.0, {0.0}, &d, &sweeps);
  ASSERT_GE(sweeps, 140);
  const Consistency& c = r[0];
  ASSERT_GE(c.n, sweeps - 10);
  print("outdoor_park", c, d);
  EXPECT_GT(c.nees_stated, 0.4);
  EXPECT_LT(c.nees_stated, 2.5);
}

// The IMU velocity guess (LidarOdometryOptions::imu_velocity_guess, off by default) makes the
// measurements more accurate; the covariance (calibrated without it, the constant-velocity
// deskew term kept) must stay consistent, on the conservative side.
TEST(LidarSimConsistency, ImuVelocityGuessStaysConsistent) {
  for (const char* scenario : {"indoor_hall", "outdoor_park"}) {
    l::DegeneracyOptions d;
    int sweeps = 0;
    const std::vector<Consistency> r = run(scenario, 15.0, {0.0}, &d, &sweeps, true);
    ASSERT_GE(sweeps, 140);
    const Consistency& c = r[0];
    ASSERT_GE(c.n, sweeps - 10);
    print((std::string(scenario) + " with the IMU velocity guess").c_str(), c, d);
    EXPECT_GT(c.nees_stated, 0.3) << scenario;
    EXPECT_LT(c.nees_stated, 2.5) << scenario;
  }
}

}  // namespace
