#include "dynamic_fusion_slam/core/pipeline/pipeline.h"

#include "dynamic_fusion_slam/core/eval/quantile.h"
#include "dynamic_fusion_slam/core/lidar/body_frame.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace dynamic_fusion_slam {
namespace core {

LatencySummary summarise(const std::vector<LatencyRecord>& records) {
  std::vector<double> ms;
  ms.reserve(records.size());
  for (const auto& r : records) ms.push_back(r.milliseconds);
  return summarise(std::move(ms));
}

LatencySummary summarise(std::vector<double> ms) {
  LatencySummary s;
  s.count = ms.size();
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  double sum = 0.0;
  for (double v : ms) sum += v;
  s.mean = sum / static_cast<double>(ms.size());
  s.median = eval::quantileOfSorted(ms, 0.5);
  s.p99 = eval::quantileOfSorted(ms, 0.99);
  s.max = ms.back();
  return s;
}

Pipeline::Pipeline(std::unique_ptr<Estimator> estimator) : estimator_(std::move(estimator)) {}

void Pipeline::record() {
  if (!estimator_->hasState()) return;
  const NavState s = estimator_->state();
  if (!trajectory_.empty() && !(s.t > trajectory_.back().t)) return;
  trajectory_.push_back({s.t, s.pose});
}

void Pipeline::addImu(const ImuSample& sample) {
  // Buffered with or without a LiDAR front-end: in bag playback it is installed at the first
  // sweep (once the extrinsic is known), and that sweep needs the IMU before it for deskew.
  if (sample.gyro.allFinite() && std::isfinite(sample.t)) {
    lidar::appendImuSample(&lidar_imu_, sample, lidar_imu_seconds_);
  }
  std::string why;
  if (!estimator_->addImu(sample, &why)) {
    rejections_.push_back(why);
    return;
  }
  record();
}

void Pipeline::addMeasurement(const SensorMeasurement& m) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  const bool ok = estimator_->addMeasurement(m, &why);
  const auto t1 = std::chrono::steady_clock::now();
  latencies_.push_back({m.t_end, m.sensor_id,
                        std::chrono::duration<double, std::milli>(t1 - t0).count(), ok});
  if (!ok) {
    rejections_.push_back(why);
    return;
  }
  record();
  status_log_.push_back(estimator_->status());
}

void Pipeline::setVisualOdometry(std::unique_ptr<visual::VisualOdometry> vo) {
  visual_ = std::move(vo);
}

void Pipeline::feedVisual(const visual::VisualOdometryResult& r, double frontend_ms) {
  ++visual_frames_;
  if (r.measurement.valid) ++visual_valid_;
  if (!r.reason.empty()) ++visual_drops_[r.reason.substr(0, r.reason.find(':'))];
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  const bool ok = estimator_->addMeasurement(r.measurement, &why);
  const auto t1 = std::chrono::steady_clock::now();
  latencies_.push_back({r.measurement.t_end, r.measurement.sensor_id,
                        frontend_ms + std::chrono::duration<double, std::milli>(t1 - t0).count(),
                        ok});
  if (!ok) {
    rejections_.push_back(why);
    return;
  }
  record();
  status_log_.push_back(estimator_->status());
}

visual::VisualOdometryResult Pipeline::addStereo(double t_left, double t_right,
                                                 const cv::Mat& left, const cv::Mat& right) {
  if (!visual_) {
    visual::VisualOdometryResult r;
    r.measurement.valid = false;
    r.reason = "no visual front-end configured";
    ++visual_frames_;
    ++visual_drops_[r.reason];
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  visual::VisualOdometryResult r = visual_->processStereo(t_left, t_right, left, right);
  feedVisual(r, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count());
  return r;
}

visual::VisualOdometryResult Pipeline::addRgbd(double t, const cv::Mat& image,
                                               const cv::Mat& depth) {
  if (!visual_) {
    visual::VisualOdometryResult r;
    r.measurement.valid = false;
    r.reason = "no visual front-end configured";
    ++visual_frames_;
    ++visual_drops_[r.reason];
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  visual::VisualOdometryResult r = visual_->processRgbd(t, image, depth);
  feedVisual(r, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count());
  return r;
}

std::string Pipeline::setLidarOdometry(std::unique_ptr<lidar::LidarOdometry> lo,
                                       const Pose3& T_base_lidar) {
  if (!lo) {
    lidar_.reset();
    return "";
  }
  lidar::LidarOdometryOptions o = lo->options();
  o.R_lidar_imu = T_base_lidar.linear().transpose();
  const std::string err = lo->setOptions(o);
  if (!err.empty()) return err;
  lidar_ = std::move(lo);
  lidar_imu_seconds_ = lidar_->imuBufferSeconds();
  T_base_lidar_ = T_base_lidar;
  return "";
}

lidar::LidarResult Pipeline::addLidarSweep(const lidar::LidarSweep& sweep) {
  ++lidar_sweeps_;
  if (!lidar_) {
    lidar::LidarResult r;
    r.reason = "no lidar front-end configured";
    ++lidar_drops_[r.reason];
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ImuSample> imu = lidar::imuSamplesFrom(lidar_imu_, lidar_->imuNeededFrom());
  lidar::LidarResult r = lidar_->process(sweep, imu.empty() ? nullptr : &imu);
  const double frontend_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!r.reason.empty()) ++lidar_drops_[r.reason.substr(0, r.reason.find(':'))];
  if (!r.valid) return r;  // the map-building first sweep or a dropped one: nothing to fuse
  ++lidar_valid_;
  const SensorMeasurement m = lidar::toBodyFrame(r.measurement, T_base_lidar_);
  const auto t1 = std::chrono::steady_clock::now();
  std::string why;
  const bool ok = estimator_->addMeasurement(m, &why);
  const auto t2 = std::chrono::steady_clock::now();
  latencies_.push_back({m.t_end, m.sensor_id,
                        frontend_ms + std::chrono::duration<double, std::milli>(t2 - t1).count(),
                        ok});
  if (!ok) {
    rejections_.push_back(why);
    return r;
  }
  record();
  status_log_.push_back(estimator_->status());
  return r;
}

void Pipeline::writeStatusCsv(std::ostream& out) const {
  out << "t,sensor_id,weight,score,state,health,mode\n";
  for (const auto& st : status_log_) {
    for (const auto& s : st.sensors) {
      out << std::fixed << st.t << ',' << s.sensor_id << ',' << s.weight << ',' << s.score << ','
          << sensorStateName(s.state) << ',' << s.health << ',' << fusionModeName(st.mode) << '\n';
    }
  }
}

void Pipeline::writeLatencyCsv(std::ostream& out) const {
  out << "t,sensor_id,ms,accepted\n";
  for (const auto& r : latencies_) {
    out << std::fixed << r.t << ',' << r.sensor_id << ',' << r.milliseconds << ','
        << (r.accepted ? 1 : 0) << '\n';
  }
}

}  // namespace core
}  // namespace dynamic_fusion_slam
