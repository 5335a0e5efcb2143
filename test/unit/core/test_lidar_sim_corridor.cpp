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

#include <cmath>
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

TEST(LidarSimCorridor, DegenerateDirectionIsTheCorridorAxis) {
  sim::ScenarioOptions so =
      sim::loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/corridor.yaml");
  so.duration = 4.0;
  so.camera.enabled = false;
  so.wheel.enabled = false;
  so.faults.clear();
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

}  // namespace
