// The simulator's corridor (LiDAR-degenerate along world +x) through LidarOdometry: the
// degeneracy measure flags the sweeps, and the flagged direction (LiDAR frame at the sweep
// end, rotated into the world with the true pose) lies within 20 degrees of the corridor axis;
// the covariance is large along it. Camera and wheels off, no faults, a short run.
#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"
#include "dynamic_fusion_slam/core/pipeline/sim_lidar.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include "test_lidar_sim_sink.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
namespace l = dynamic_fusion_slam::core::lidar;

namespace {

Pose3 gtAt(const Trajectory& gt, double t) {
  const StampedPose* best = &gt.front();
  for (const auto& s : gt)
    if (std::abs(s.t - t) < std::abs(best->t - t)) best = &s;
  return best->pose;
}

/// The corridor scenario, LiDAR and IMU only, without faults, for @p duration [s].
sim::ScenarioOptions lidarOnlyCorridor(double duration) {
  sim::ScenarioOptions so =
      sim::loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/corridor.yaml");
  so.duration = duration;
  so.camera.enabled = false;
  so.wheel.enabled = false;
  so.faults.clear();
  return so;
}

TEST(LidarSimCorridor, DegenerateDirectionIsTheCorridorAxis) {
  const sim::ScenarioOptions so = lidarOnlyCorridor(4.0);
  sim::Simulator simulator(so);
  ASSERT_GT(simulator.world().degenerateAxis().norm(), 0.5);
  const Vec3 axis = simulator.world().degenerateAxis().normalized();
  EXPECT_GT(std::abs(axis.x()), 0.99) << "the corridor runs along world x";

  l::LidarOdometryOptions opt = simLidarOptions(so.lidar);
  opt.R_lidar_imu =
      simulator.rig().T_base_lidar.linear().transpose() * simulator.rig().T_base_imu.linear();
  l::LidarOdometry lo(opt);
  dfs_test::LidarSimSink sink(lo);
  simulator.run(sink);
  const Pose3 T_base_lidar = simulator.rig().T_base_lidar;

  EXPECT_GE(sink.sweeps, 39);
  ASSERT_GE(sink.valid, 20) << "the corridor is degenerate along one axis only: most sweeps register";
  int flagged = 0, within = 0;
  double worst = 0.0, sum = 0.0;
  for (const SensorMeasurement& f : sink.measurements) {  // LiDAR frame at t_end
    if (!(f.quality.degeneracy > 0.0) || f.quality.degenerate_direction.norm() < 0.5) continue;
    ++flagged;
    const Vec3 d_world =
        (gtAt(sink.gt, f.t_end) * T_base_lidar).linear() * f.quality.degenerate_direction.normalized();
    const double angle = std::acos(std::min(1.0, std::abs(d_world.dot(axis)))) * 180.0 / M_PI;
    worst = std::max(worst, angle);
    sum += angle;
    if (angle <= 20.0) ++within;
    // The degenerate direction carries a large variance (information clamped), not a
    // confident answer: the variance along it dominates the translational block.
    const Mat3 Ct = f.covariance.topLeftCorner<3, 3>();
    const double var_along = f.quality.degenerate_direction.normalized().dot(Ct * f.quality.degenerate_direction.normalized());
    EXPECT_GT(var_along, 0.5 * Eigen::SelfAdjointEigenSolver<Mat3>(Ct).eigenvalues().maxCoeff());
  }
  std::printf("corridor: %d sweeps, %d valid, %d flagged degenerate; angle to the corridor axis "
              "mean %.2f deg, worst %.2f deg\n",
              sink.sweeps, sink.valid, flagged, flagged ? sum / flagged : 0.0, worst);
  ASSERT_GE(flagged, sink.valid * 8 / 10) << "the corridor must be flagged in most sweeps";
  EXPECT_EQ(within, flagged) << "worst angle " << worst << " deg";
  EXPECT_LE(worst, 20.0);
}

// The partially degenerate sweeps (measure between 0 and 1: not clamped, not remapped) must
// not be confident wrong answers: the error along the corridor axis (exact simulated truth,
// LiDAR frame at t_end), divided by the stated sigma along the flagged direction (the
// corridor axis when a sweep is not flagged), stays within 3 in at least 95 % of the steps.
TEST(LidarSimCorridor, AlongAxisErrorCoveredByTheStatedSigma) {
  const sim::ScenarioOptions so = lidarOnlyCorridor(30.0);
  sim::Simulator simulator(so);
  const Vec3 axis = simulator.world().degenerateAxis().normalized();
  l::LidarOdometryOptions opt = simLidarOptions(so.lidar);
  opt.R_lidar_imu =
      simulator.rig().T_base_lidar.linear().transpose() * simulator.rig().T_base_imu.linear();
  l::LidarOdometry lo(opt);
  dfs_test::LidarSimSink sink(lo);
  simulator.run(sink);
  const Pose3 T_bl = simulator.rig().T_base_lidar;
  ASSERT_GE(sink.valid, 250);

  // Bins of the degeneracy measure: 0, (0, 0.5], (0.5, 1), 1.
  const char* names[4] = {"0", "(0,0.5]", "(0.5,1)", "1"};
  int n[4] = {0, 0, 0, 0}, covered[4] = {0, 0, 0, 0};
  double sq_err[4] = {0, 0, 0, 0}, sum_sigma[4] = {0, 0, 0, 0}, worst[4] = {0, 0, 0, 0};
  int total = 0, total_covered = 0;
  for (const SensorMeasurement& m : sink.measurements) {
    const Pose3 Ts = simulator.trajectory().pose(m.t_start) * T_bl;
    const Pose3 Te = simulator.trajectory().pose(m.t_end) * T_bl;
    const Pose3 E = m.pose.inverse() * (Ts.inverse() * Te);
    const bool flagged = m.quality.degeneracy > 0.0 && m.quality.degenerate_direction.norm() > 0.5;
    const Vec3 d = flagged ? Vec3(m.quality.degenerate_direction.normalized())
                           : Vec3(Te.linear().transpose() * axis);
    const double err = std::abs(E.translation().dot(d));
    const double sigma = std::sqrt(d.dot(m.covariance.topLeftCorner<3, 3>() * d));
    const double z = err / sigma;
    const int b = m.quality.degeneracy <= 0.0 ? 0 : m.quality.degeneracy <= 0.5 ? 1 : m.quality.degeneracy < 1.0 ? 2 : 3;
    ++n[b];
    sq_err[b] += err * err;
    sum_sigma[b] += sigma;
    worst[b] = std::max(worst[b], z);
    if (z <= 3.0) ++covered[b], ++total_covered;
    ++total;
  }
  for (int b = 0; b < 4; ++b) {
    if (n[b] == 0) continue;
    std::printf("corridor degeneracy %-8s: %3d steps, along-axis error rms %.4f m, mean sigma %.4f m, "
                "within 3 sigma %3d (worst %.1f)\n",
                names[b], n[b], std::sqrt(sq_err[b] / n[b]), sum_sigma[b] / n[b], covered[b], worst[b]);
  }
  std::printf("corridor: %d of %d steps within 3 sigma along the axis\n", total_covered, total);
  EXPECT_GE(total_covered, total * 95 / 100);
}

}  // namespace
