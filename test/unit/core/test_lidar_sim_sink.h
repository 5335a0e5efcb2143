// Shared by the simulator-driven LiDAR tests: a SimSink that feeds every sweep (with the IMU
// samples so far, in the IMU's own frame, for deskew) into a LidarOdometry and keeps the valid
// measurements and the ground truth.
#pragma once

#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"
#include "dynamic_fusion_slam/core/pipeline/sim_lidar.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include <vector>

namespace dfs_test {

class LidarSimSink : public dynamic_fusion_slam::core::sim::SimSink {
 public:
  explicit LidarSimSink(dynamic_fusion_slam::core::lidar::LidarOdometry& lo) : lo_(lo) {}
  void onImu(const dynamic_fusion_slam::core::ImuSample& s) override {
    imu_.push_back(s);
    if (imu_.size() > 400) imu_.erase(imu_.begin(), imu_.begin() + 200);
  }
  void onLidar(const dynamic_fusion_slam::core::sim::LidarScan& scan) override {
    const auto r = lo_.process(dynamic_fusion_slam::core::sweepFromSim(scan), &imu_);
    ++sweeps;
    if (!r.valid) return;
    ++valid;
    measurements.push_back(r.measurement);
  }
  void onGroundTruth(const dynamic_fusion_slam::core::NavState& s) override {
    gt.push_back({s.t, s.pose});
  }
  int sweeps = 0, valid = 0;
  std::vector<dynamic_fusion_slam::core::SensorMeasurement> measurements;
  dynamic_fusion_slam::core::Trajectory gt;

 private:
  dynamic_fusion_slam::core::lidar::LidarOdometry& lo_;
  std::vector<dynamic_fusion_slam::core::ImuSample> imu_;
};

}  // namespace dfs_test
