/**
 * @file pipeline.h
 * @brief The whole method in one process, without ROS: inputs in time order go through the
 * same core objects the nodelets own (front-ends, estimator), and the pipeline records the
 * trajectory, the per-frame latency and the weights/health log. The offline runner, the
 * benchmarks and the demo drive it from a bag or straight from the simulator.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/estimator.h"

#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// Time the pipeline spent on one measurement (frame), from input to updated state.
struct LatencyRecord {
  double t = 0.0;           ///< stamp of the measurement [s]
  std::string sensor_id;
  double milliseconds = 0.0;
  bool accepted = false;
};

/// Median and 99th percentile of a set of latencies [ms].
struct LatencySummary {
  std::size_t count = 0;
  double mean = 0.0;
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};
LatencySummary summarise(const std::vector<LatencyRecord>& records);

class Pipeline {
 public:
  explicit Pipeline(std::unique_ptr<Estimator> estimator);

  /// IMU sample in the body frame.
  void addImu(const ImuSample& sample);
  /// A front-end or odometry measurement (body frame).
  void addMeasurement(const SensorMeasurement& m);

  const Estimator& estimator() const { return *estimator_; }
  Estimator& estimator() { return *estimator_; }
  /// Poses recorded whenever the estimate's time advanced.
  const Trajectory& trajectory() const { return trajectory_; }
  const std::vector<LatencyRecord>& latencies() const { return latencies_; }
  const std::vector<FusionStatus>& statusLog() const { return status_log_; }
  /// Inputs refused by the estimator, with the reason.
  const std::vector<std::string>& rejections() const { return rejections_; }

  /// CSV: t,sensor_id,weight,score,state,health,mode for each logged status.
  void writeStatusCsv(std::ostream& out) const;
  /// CSV: t,sensor_id,ms,accepted.
  void writeLatencyCsv(std::ostream& out) const;

 private:
  void record();

  std::unique_ptr<Estimator> estimator_;
  Trajectory trajectory_;
  std::vector<LatencyRecord> latencies_;
  std::vector<FusionStatus> status_log_;
  std::vector<std::string> rejections_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
