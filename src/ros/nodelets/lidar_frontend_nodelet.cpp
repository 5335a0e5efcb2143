/**
 * @file lidar_frontend_nodelet.cpp
 * @brief Thin ROS shell around core::lidar::LidarOdometry: `points_raw` sweeps (and `imu/data`
 * for deskew) in, dynamic_fusion_slam/SensorMeasurement on `measurements` out, expressed in
 * base_link with the LiDAR extrinsic from TF (/tf_static) via core::lidar::toBodyFrame; lazy
 * `lidar/registered_scan` and `lidar/local_map` (PointCloud2 in the front-end's own odometry
 * frame `odom_frame`, identity at the first sweep) and /diagnostics (rate, quality figures,
 * drops per reason).
 *
 * Bad input (empty, all-NaN, missing or mistyped fields, duplicate or older stamps, absurd
 * ranges, unknown frame, core rejections) costs the sweep only: throttled warning, a
 * diagnostics key `drop_<reason>`, the front-end's state and map untouched.
 */
#include "dynamic_fusion_slam/core/lidar/body_frame.h"
#include "dynamic_fusion_slam/ros/conversions.h"
#include "dynamic_fusion_slam/ros/drop_reporter.h"
#include "dynamic_fusion_slam/ros/lidar_conversions.h"
#include "dynamic_fusion_slam/ros/lidar_parameters.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <dynamic_fusion_slam/LidarConfig.h>
#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <dynamic_reconfigure/server.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <boost/make_shared.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <mutex>

namespace dynamic_fusion_slam {

namespace {
/// Diagnostics key of a core rejection reason.
std::string dropKey(const std::string& reason) {
  return dropKeyOf(reason, {
      {"duplicate", "timestamp_duplicate"}, {"non-monotonic", "timestamp_backwards"},
      {"ends before", "timestamp_backwards"}, {"stamp", "timestamp"},
      {"empty", "empty"},                   {"NaN", "all_nan"},
      {"non-finite", "all_nan"},            {"range", "absurd_range"},
      {"too few valid points", "too_few_points"}, {"too few planar", "too_few_features"},
      {"registration", "registration_failed"},    {"implausibly", "implausible_motion"},
      {"options", "invalid_options"}});
}
}  // namespace

class LidarFrontendNodelet : public nodelet::Nodelet {
 public:
  LidarFrontendNodelet() = default;

 private:
  void onInit() override;
  void cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void imuCb(const sensor_msgs::Imu::ConstPtr& msg);
  void reconfigureCb(dynamic_fusion_slam::LidarConfig& config, uint32_t level);
  void timerCb(const ros::TimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  bool lookup(const std::string& target, const std::string& source, core::Pose3* T,
              std::string* why);
  void drop(const std::string& key, const std::string& why);
  void publishClouds(const std_msgs::Header& header, const core::lidar::LidarResult& r);

  LidarNodeletOptions options_;
  core::lidar::LidarOdometryOptions lo_options_;
  std::unique_ptr<core::lidar::LidarOdometry> lo_;
  std::string odom_frame_ = "lidar_odom";
  std::string lidar_frame_;  ///< the frame of the extrinsic in use ("" until known)
  core::Pose3 T_base_lidar_ = core::Pose3::Identity();
  std::map<std::string, core::Mat3> R_base_imu_;  ///< per IMU frame (static extrinsics)
  std::deque<core::ImuSample> imu_;              ///< base frame, time ordered
  std::mutex mutex_;

  ros::Publisher meas_pub_, scan_pub_, map_pub_;
  ros::Subscriber cloud_sub_, imu_sub_;
  std::unique_ptr<dynamic_reconfigure::Server<dynamic_fusion_slam::LidarConfig>> reconfigure_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> freq_;
  double freq_min_ = 7.0, freq_max_ = 13.0;
  ros::Timer timer_;

  long sweeps_ = 0, published_ = 0, valid_ = 0, imu_count_ = 0;
  long map_restarts_ = 0;  ///< local map restarted after a gap (LidarResult::map_restarted)
  ros::Time last_stamp_;
  core::lidar::LidarResult last_;
  conversions::CloudFields last_fields_;
  DropReporter drops_;
};

void LidarFrontendNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
  updater_->setHardwareID("dynamic_fusion_slam_lidar");
  std::string err = loadLidarOptions(pnh, options_);
  pnh.param("odom_frame", odom_frame_, odom_frame_);
  if (odom_frame_.empty() || odom_frame_[0] == '/') err += "odom_frame must be non-empty without '/'; ";
  if (err.empty()) {
    applyLidarStatic(options_, lo_options_);
    err = lo_options_.validate();
  }
  if (!err.empty()) {
    NODELET_FATAL("lidar: invalid parameters, not starting: %s", err.c_str());
    updater_->add("parameters", [err](diagnostic_updater::DiagnosticStatusWrapper& s) {
      s.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters: " + err);
    });
    timer_ = pnh.createTimer(ros::Duration(1.0), &LidarFrontendNodelet::timerCb, this);
    return;
  }
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  lo_ = std::make_unique<core::lidar::LidarOdometry>(lo_options_);
  // The server calls reconfigureCb once with the defaults / rosparams: the tunables land in
  // lo_options_ before the first sweep.
  reconfigure_ =
      std::make_unique<dynamic_reconfigure::Server<dynamic_fusion_slam::LidarConfig>>(pnh);
  reconfigure_->setCallback(boost::bind(&LidarFrontendNodelet::reconfigureCb, this,
                                        boost::placeholders::_1, boost::placeholders::_2));

  meas_pub_ = nh.advertise<dynamic_fusion_slam::SensorMeasurement>("measurements", 50);
  // Built and published only while someone listens.
  scan_pub_ = nh.advertise<sensor_msgs::PointCloud2>("lidar/registered_scan", 2);
  map_pub_ = nh.advertise<sensor_msgs::PointCloud2>("lidar/local_map", 1);

  freq_min_ = options_.expected_rate * (1.0 - options_.rate_tolerance);
  freq_max_ = options_.expected_rate * (1.0 + options_.rate_tolerance);
  freq_ = std::make_unique<diagnostic_updater::FrequencyStatus>(
      diagnostic_updater::FrequencyStatusParam(&freq_min_, &freq_max_, 0.0, 10),
      "measurement rate");
  updater_->add(*freq_);
  updater_->add("lidar front-end", this, &LidarFrontendNodelet::diagnose);

  cloud_sub_ = nh.subscribe("points_raw", options_.queue_size, &LidarFrontendNodelet::cloudCb, this);
  if (options_.use_imu) imu_sub_ = nh.subscribe("imu/data", 400, &LidarFrontendNodelet::imuCb, this);
  timer_ = pnh.createTimer(ros::Duration(0.5), &LidarFrontendNodelet::timerCb, this);
  NODELET_INFO("lidar: front-end '%s', %d rings, FOV [%.1f, %.1f] deg, IMU deskew %s, body frame %s",
               options_.sensor_id.c_str(), options_.num_rings, options_.vertical_fov_min_deg,
               options_.vertical_fov_max_deg, options_.use_imu ? "on" : "off",
               options_.base_frame.c_str());
}

void LidarFrontendNodelet::reconfigureCb(dynamic_fusion_slam::LidarConfig& config, uint32_t) {
  cleanLidarConfig(config);
  std::lock_guard<std::mutex> lock(mutex_);
  core::lidar::LidarOdometryOptions o = lo_options_;
  applyLidarConfig(config, o);
  const std::string err = lo_->setOptions(o);
  if (!err.empty()) {
    NODELET_ERROR("lidar: reconfigure refused (%s); keeping the previous tunables", err.c_str());
    return;
  }
  lo_options_ = o;
}

void LidarFrontendNodelet::drop(const std::string& key, const std::string& why) {
  drops_.add(key, why);
  NODELET_WARN_THROTTLE(options_.warn_throttle, "lidar: sweep dropped (%s): %s", key.c_str(),
                        why.c_str());
}

bool LidarFrontendNodelet::lookup(const std::string& target, const std::string& source,
                                  core::Pose3* T, std::string* why) {
  if (target == source) {
    *T = core::Pose3::Identity();
    return true;
  }
  try {
    const auto tf = tf_buffer_->lookupTransform(target, source, ros::Time(0),
                                                ros::Duration(options_.tf_timeout));
    *T = conversions::fromMsg(tf.transform);
    if (!T->matrix().allFinite()) {
      *why = "non-finite transform " + target + " <- " + source;
      return false;
    }
    return true;
  } catch (const tf2::TransformException& e) {
    *why = "no transform " + target + " <- " + source + ": " + e.what();
    return false;
  }
}

void LidarFrontendNodelet::imuCb(const sensor_msgs::Imu::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string frame = msg->header.frame_id.empty() ? options_.base_frame : msg->header.frame_id;
  auto it = R_base_imu_.find(frame);
  if (it == R_base_imu_.end()) {
    core::Pose3 T;
    std::string why;
    if (!lookup(options_.base_frame, frame, &T, &why)) {
      NODELET_WARN_THROTTLE(options_.warn_throttle, "lidar: IMU sample ignored for deskew: %s",
                            why.c_str());
      return;
    }
    it = R_base_imu_.emplace(frame, T.linear()).first;
  }
  core::ImuSample s = conversions::fromMsg(*msg);
  if (!std::isfinite(s.t) || !s.gyro.allFinite() || !s.accel.allFinite()) return;
  s.gyro = it->second * s.gyro;
  s.accel = it->second * s.accel;
  // Out of order: ignored for deskew.
  if (!core::lidar::appendImuSample(&imu_, s, std::max(options_.imu_buffer, lo_->imuBufferSeconds()))) return;
  ++imu_count_;
}

void LidarFrontendNodelet::cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++sweeps_;
  const ros::Time stamp = msg->header.stamp;
  if (!last_stamp_.isZero() && stamp == last_stamp_)
    return drop("timestamp_duplicate", "stamp equal to the previous sweep's");
  if (!last_stamp_.isZero() && stamp < last_stamp_)
    return drop("timestamp_backwards", "stamp older than the previous sweep's");
  const std::string frame = !options_.lidar_frame.empty() ? options_.lidar_frame : msg->header.frame_id;
  if (frame.empty()) return drop("unknown_frame", "cloud without frame_id (set ~lidar_frame)");
  if (frame != lidar_frame_) {
    core::Pose3 T;
    std::string why;
    if (!lookup(options_.base_frame, frame, &T, &why)) return drop("unknown_frame", why);
    if (!lidar_frame_.empty()) {
      NODELET_WARN("lidar: cloud frame changed from %s to %s; map reset", lidar_frame_.c_str(),
                   frame.c_str());
      lo_->reset();
    }
    lidar_frame_ = frame;
    T_base_lidar_ = T;
    // Body-frame IMU -> LiDAR frame for the gyro deskew.
    lo_options_.R_lidar_imu = T.linear().transpose();
    lo_->setOptions(lo_options_);
  }

  core::lidar::LidarSweep sweep;
  conversions::CloudFields fields;
  const std::string err = conversions::sweepFromMsg(*msg, &sweep, &fields);
  last_fields_ = fields;
  if (!err.empty()) return drop(err.substr(0, err.find(':')), err);
  if (sweep.points.empty()) return drop("empty", "cloud without points");
  if (fields.non_finite == fields.points) return drop("all_nan", "every point is NaN/Inf");
  std::size_t absurd = 0;
  const double max_r2 = lo_options_.preprocess.max_range * lo_options_.preprocess.max_range;
  for (const auto& p : sweep.points) {
    const double r2 = static_cast<double>(p.x) * p.x + static_cast<double>(p.y) * p.y +
                      static_cast<double>(p.z) * p.z;
    if (std::isfinite(r2) && r2 > max_r2) ++absurd;
  }
  const std::size_t finite = fields.points - fields.non_finite;
  if (static_cast<double>(absurd) > options_.max_absurd_share * static_cast<double>(finite))
    return drop("absurd_range", std::to_string(absurd) + " of " + std::to_string(finite) +
                                    " returns beyond max_range");
  if (!fields.note.empty()) {
    NODELET_WARN_THROTTLE(options_.warn_throttle, "lidar: %s", fields.note.c_str());
  }

  const bool want_scan = scan_pub_.getNumSubscribers() > 0;
  if (want_scan != lo_options_.want_registered_scan) {
    lo_options_.want_registered_scan = want_scan;
    lo_->setOptions(lo_options_);
  }
  const std::vector<core::ImuSample> imu = core::lidar::imuSamplesFrom(imu_, lo_->imuNeededFrom());
  const core::lidar::LidarResult r = lo_->process(sweep, imu.empty() ? nullptr : &imu);
  last_ = r;
  if (!r.valid && !r.map_initialised) return drop(dropKey(r.reason), r.reason);
  last_stamp_ = stamp;
  publishClouds(msg->header, r);
  if (!r.valid) {  // first sweep, or lost after a gap: the map exists (again), no motion yet
    if (r.map_restarted) {
      ++map_restarts_;
      NODELET_WARN_THROTTLE(options_.warn_throttle, "lidar: %s", r.reason.c_str());
    }
    updater_->update();
    return;
  }
  const core::SensorMeasurement m = core::lidar::toBodyFrame(r.measurement, T_base_lidar_);
  if (!m.pose.matrix().allFinite() || !m.covariance.allFinite())
    return drop("non_finite", "front-end produced a non-finite measurement");
  auto out = boost::make_shared<dynamic_fusion_slam::SensorMeasurement>(
      conversions::toMsg(m, options_.base_frame));
  meas_pub_.publish(out);  // never touched after this
  ++published_;
  ++valid_;
  freq_->tick();
  updater_->update();
}

void LidarFrontendNodelet::publishClouds(const std_msgs::Header& header,
                                         const core::lidar::LidarResult& r) {
  if (r.registered_scan && scan_pub_.getNumSubscribers() > 0) {
    auto msg = boost::make_shared<sensor_msgs::PointCloud2>();
    conversions::cloudToMsg(*r.registered_scan, msg.get());
    msg->header.stamp = header.stamp;
    msg->header.frame_id = odom_frame_;
    scan_pub_.publish(msg);
  }
  if (r.keyframe_added && map_pub_.getNumSubscribers() > 0) {
    core::lidar::Cloud map = *lo_->localMap().planeCloud();
    map += *lo_->localMap().edgeCloud();
    auto msg = boost::make_shared<sensor_msgs::PointCloud2>();
    conversions::cloudToMsg(map, msg.get());
    msg->header.stamp = header.stamp;
    msg->header.frame_id = odom_frame_;
    map_pub_.publish(msg);
  }
}

void LidarFrontendNodelet::timerCb(const ros::TimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  updater_->update();
}

void LidarFrontendNodelet::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const core::QualityFigures& q = last_.measurement.quality;
  if (lidar_frame_.empty()) stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "waiting for sweeps / TF");
  else if (last_.valid) stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "tracking");
  else if (last_.map_restarted) stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, last_.reason);
  else if (last_.map_initialised) stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "tracking");
  else stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no valid motion: " + last_.reason);
  if (last_.valid && q.degeneracy > 0.5)
    stat.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN, "degenerate geometry");
  stat.add("sensor_id", options_.sensor_id);
  stat.add("lidar_frame", lidar_frame_);
  stat.addf("sweeps", "%ld", sweeps_);
  stat.addf("published", "%ld", published_);
  stat.addf("valid", "%ld", valid_);
  stat.addf("map_restarts", "%ld", map_restarts_);
  stat.addf("imu_samples", "%ld", imu_count_);
  stat.addf("input_points", "%zu", last_.preprocess.input_points);
  stat.addf("kept_points", "%zu", last_.preprocess.kept_points);
  stat.addf("non_finite_points", "%zu", last_.preprocess.non_finite);
  stat.addf("out_of_range_points", "%zu", last_.preprocess.out_of_range);
  stat.add("fields", std::string(last_fields_.ring ? "ring " : "") +
                         (last_fields_.time ? "time(" + last_fields_.time_field + ") " : "") +
                         (last_fields_.intensity ? "intensity" : ""));
  stat.add("fallbacks", last_.note);
  stat.addf("edges", "%zu", last_.features.edges);
  stat.addf("planes", "%zu", last_.features.planes);
  stat.addf("feature_count", "%d", q.feature_count);
  stat.addf("inlier_ratio", "%.3f", q.inlier_ratio);
  stat.addf("residual_rms_m", "%.4f", q.residual_rms);
  stat.addf("degeneracy", "%.3f", q.degeneracy);
  stat.addf("degenerate_direction", "%.3f %.3f %.3f", q.degenerate_direction.x(),
            q.degenerate_direction.y(), q.degenerate_direction.z());
  const auto& e = q.hessian_eigenvalues;
  stat.addf("hessian_eigenvalues", "%.3g %.3g %.3g %.3g %.3g %.3g", e[0], e[1], e[2], e[3], e[4], e[5]);
  stat.addf("dropout_count", "%d", q.dropout_count);
  stat.addf("keyframes", "%zu", lo_ ? lo_->localMap().keyframeCount() : std::size_t(0));
  stat.addf("sweep_ms", "%.2f", last_.timing.total_ms);
  stat.addf("deskew_ms", "%.2f", last_.timing.deskew_ms);
  stat.addf("features_ms", "%.2f", last_.timing.features_ms);
  stat.addf("registration_ms", "%.2f", last_.timing.registration_ms);
  drops_.report(stat, "sweeps dropped");
}

}  // namespace dynamic_fusion_slam

PLUGINLIB_EXPORT_CLASS(dynamic_fusion_slam::LidarFrontendNodelet, nodelet::Nodelet)
