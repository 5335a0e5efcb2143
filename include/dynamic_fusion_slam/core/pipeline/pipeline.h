/**
 * @file pipeline.h
 * @brief The whole method in one process, without ROS: inputs in time order go through the
 * same core objects the nodelets own (front-ends, estimator), and the pipeline records the
 * trajectory, the per-frame latency and the weights/health log. The offline runner, the
 * benchmarks and the demo drive it from a bag or straight from the simulator.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/estimator.h"
#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"
#include "dynamic_fusion_slam/core/visual/visual_odometry.h"

#include <opencv2/core.hpp>

#include <deque>
#include <map>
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
/// The same of plain latencies [ms] (median and p99 linear between the order statistics).
LatencySummary summarise(std::vector<double> milliseconds);

class Pipeline {
 public:
  explicit Pipeline(std::unique_ptr<Estimator> estimator);

  /// IMU sample in the body frame.
  void addImu(const ImuSample& sample);
  /// A front-end or odometry measurement (body frame).
  void addMeasurement(const SensorMeasurement& m);

  /// Gives the pipeline its own visual front-end (replaces any previous one; nullptr removes
  /// it). addStereo / addRgbd run it; configure its camera model before handing it over.
  void setVisualOdometry(std::unique_ptr<visual::VisualOdometry> vo);
  bool hasVisualOdometry() const { return static_cast<bool>(visual_); }
  /// The owned front-end, or nullptr.
  const visual::VisualOdometry* visualOdometry() const { return visual_.get(); }

  /**
   * Gives the pipeline its own LiDAR front-end (nullptr removes it). @p T_base_lidar [m, rad]
   * is the extrinsic LiDAR -> body: the IMU samples addImu() receives (body frame) are
   * buffered for deskew (the last second, also before a front-end is installed, so that a
   * front-end set up at the first sweep deskews it) with R_lidar_imu = R_base_lidar^T (set
   * here in the front-end's options), and each measurement is converted to the body frame
   * (lidar::toBodyFrame).
   * Returns the front-end's option error (then nothing is installed), "" on success.
   */
  std::string setLidarOdometry(std::unique_ptr<lidar::LidarOdometry> lo,
                               const Pose3& T_base_lidar = Pose3::Identity());
  bool hasLidarOdometry() const { return static_cast<bool>(lidar_); }
  const lidar::LidarOdometry* lidarOdometry() const { return lidar_.get(); }
  /// IMU samples buffered for the LiDAR deskew (the last second).
  std::size_t lidarImuBuffered() const { return lidar_imu_.size(); }
  /**
   * One sweep (LiDAR frame, stamp = sweep start [s]) through the owned front-end with the
   * buffered IMU; its body-frame measurement goes to the estimator when valid (the first
   * sweep only builds the map). The latency record covers front-end plus estimator.
   * Without a front-end the sweep is counted as dropped.
   */
  lidar::LidarResult addLidarSweep(const lidar::LidarSweep& sweep);
  /// LiDAR sweeps seen, sweeps with a valid measurement, and drops per reason.
  long lidarSweeps() const { return lidar_sweeps_; }
  long lidarValid() const { return lidar_valid_; }
  const std::map<std::string, long>& lidarDrops() const { return lidar_drops_; }
  /**
   * One stereo pair through the owned front-end; its measurement (also an invalid one, which
   * carries the quality figures) goes to the estimator. The latency record covers front-end
   * plus estimator. @param t_left, t_right stamps [s] of the two images (unsynchronised pairs
   * are rejected by the front-end). Without a front-end the frame is counted as dropped.
   */
  visual::VisualOdometryResult addStereo(double t_left, double t_right, const cv::Mat& left,
                                         const cv::Mat& right);
  /// As above with one stamp [s] for both images.
  visual::VisualOdometryResult addStereo(double t, const cv::Mat& left, const cv::Mat& right) {
    return addStereo(t, t, left, right);
  }
  /// One RGB-D frame (image 8-bit, depth CV_32FC1 [m] or CV_16UC1 [mm]) through the front-end.
  visual::VisualOdometryResult addRgbd(double t, const cv::Mat& image, const cv::Mat& depth);
  /// Visual frames seen, frames with a valid measurement, and drops per reason.
  long visualFrames() const { return visual_frames_; }
  long visualValid() const { return visual_valid_; }
  const std::map<std::string, long>& visualDrops() const { return visual_drops_; }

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
  void feedVisual(const visual::VisualOdometryResult& r, double frontend_ms);

  std::unique_ptr<Estimator> estimator_;
  Trajectory trajectory_;
  std::vector<LatencyRecord> latencies_;
  std::vector<FusionStatus> status_log_;
  std::vector<std::string> rejections_;

  std::unique_ptr<visual::VisualOdometry> visual_;
  long visual_frames_ = 0;
  long visual_valid_ = 0;
  std::map<std::string, long> visual_drops_;  ///< reason (text before the first ':') -> count

  std::unique_ptr<lidar::LidarOdometry> lidar_;
  Pose3 T_base_lidar_ = Pose3::Identity();
  std::deque<ImuSample> lidar_imu_;  ///< body-frame IMU kept for deskew and gap bridging (always)
  /// [s] of lidar_imu_ (the LiDAR front-end's lidarImuBufferSeconds(); its defaults' before one is set)
  double lidar_imu_seconds_ = lidar::lidarImuBufferSeconds(lidar::LidarOdometryOptions());
  long lidar_sweeps_ = 0;
  long lidar_valid_ = 0;
  std::map<std::string, long> lidar_drops_;  ///< reason (text before the first ':') -> count
};

}  // namespace core
}  // namespace dynamic_fusion_slam
