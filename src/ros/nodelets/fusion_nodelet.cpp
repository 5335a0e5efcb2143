/**
 * @file fusion_nodelet.cpp
 * @brief Thin ROS shell around a core::Estimator: IMU, front-end measurements and external
 * odometry in; odometry, path, TF, sensor weights/health and /diagnostics out.
 */
#include "dynamic_fusion_slam/core/eval/tum_io.h"
#include "dynamic_fusion_slam/core/fusion/sliding_window_estimator.h"
#include "dynamic_fusion_slam/core/pipeline/pipeline.h"
#include "dynamic_fusion_slam/ros/conversions.h"
#include "dynamic_fusion_slam/ros/fusion_parameters.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <dynamic_fusion_slam/FusionConfig.h>
#include <dynamic_fusion_slam/SaveTrajectory.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <boost/make_shared.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <mutex>

namespace dynamic_fusion_slam {

class FusionNodelet : public nodelet::Nodelet {
 public:
  FusionNodelet() = default;

 private:
  void onInit() override;
  void imuCb(const sensor_msgs::Imu::ConstPtr& msg);
  void measurementCb(const dynamic_fusion_slam::SensorMeasurement::ConstPtr& msg);
  void odomCb(const nav_msgs::Odometry::ConstPtr& msg);
  void reconfigureCb(dynamic_fusion_slam::FusionConfig& config, uint32_t level);
  void statusTimerCb(const ros::TimerEvent&);
  bool saveTrajectoryCb(SaveTrajectory::Request& req, SaveTrajectory::Response& res);
  void publishState(const ros::Time& stamp);
  void recordLatencies();
  bool imuRotation(const std::string& frame, Eigen::Matrix3d& R);
  void reject(const std::string& key, const std::string& why);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  FusionNodeletOptions options_;
  std::unique_ptr<core::Estimator> estimator_;
  std::mutex mutex_;  // estimator and path: data callbacks vs timer and services

  ros::Subscriber imu_sub_, meas_sub_, odom_sub_;
  ros::Publisher odom_pub_, path_pub_, weights_pub_, health_pub_;
  ros::ServiceServer save_traj_srv_;
  ros::Timer status_timer_;
  std::unique_ptr<dynamic_reconfigure::Server<dynamic_fusion_slam::FusionConfig>> reconfigure_;
  dynamic_fusion_slam::FusionConfig config_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> odom_freq_;
  double odom_freq_min_ = 1.0, odom_freq_max_ = 1000.0;

  std::map<std::string, Eigen::Matrix3d> imu_rotations_;
  nav_msgs::Odometry::ConstPtr last_odom_;
  core::Trajectory trajectory_;
  nav_msgs::Path path_;
  std::map<std::string, std::string> rejections_;  // diagnostics key -> last reason
  std::map<std::string, int> rejection_counts_;
  // Measurement stamp (t_end) to the odometry published after the estimator processed it,
  // in ROS time (the /clock of a played bag), per measurement; the latest latency_window_.
  std::size_t latency_window_ = 5000;
  ros::Time last_stamp_;  // of the last odometry / TF published
  std::deque<double> latencies_ms_;
  std::map<std::string, std::deque<double>> sensor_latencies_ms_;
  long latency_records_done_ = 0;  // solve records counted
  // The same latency split at the measurement's arrival in this nodelet: stamp to arrival (the
  // front-end's processing and the transport) and arrival to published odometry (the fusion:
  // waiting for the IMU to cover the stamp, the solve, the next IMU step that publishes it).
  std::map<std::pair<std::string, double>, ros::Time> arrivals_;  // (sensor, t_end) -> arrival
  std::deque<double> frontend_latencies_ms_, fusion_latencies_ms_;
};

void FusionNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
  updater_->setHardwareID("dynamic_fusion_slam_fusion");
  const std::string err = loadFusionOptions(pnh, options_);
  if (!err.empty()) {
    NODELET_FATAL("fusion: invalid parameters, not starting: %s", err.c_str());
    updater_->add("parameters", [err](diagnostic_updater::DiagnosticStatusWrapper& s) {
      s.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters: " + err);
    });
    return;
  }
  estimator_ = core::makeEstimator(options_.estimator);

  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();

  odom_pub_ = nh.advertise<nav_msgs::Odometry>("odometry", 50);
  path_pub_ = nh.advertise<nav_msgs::Path>("path", 1, true);
  weights_pub_ = nh.advertise<dynamic_fusion_slam::SensorWeights>("sensor_weights", 10);
  health_pub_ = nh.advertise<dynamic_fusion_slam::SensorHealth>("sensor_health", 10);
  save_traj_srv_ = pnh.advertiseService("save_trajectory", &FusionNodelet::saveTrajectoryCb, this);

  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<dynamic_fusion_slam::FusionConfig>>(pnh);
  reconfigure_->setCallback(boost::bind(&FusionNodelet::reconfigureCb, this, boost::placeholders::_1,
                                        boost::placeholders::_2));

  odom_freq_ = std::make_unique<diagnostic_updater::FrequencyStatus>(
      diagnostic_updater::FrequencyStatusParam(&odom_freq_min_, &odom_freq_max_, 0.1, 10),
      "odometry rate");
  updater_->add(*odom_freq_);
  updater_->add("fusion", this, &FusionNodelet::diagnose);

  path_.header.frame_id = options_.map_frame;
  imu_sub_ = nh.subscribe("imu/data", 400, &FusionNodelet::imuCb, this);
  meas_sub_ = nh.subscribe("measurements", 100, &FusionNodelet::measurementCb, this);
  if (options_.use_odom_in) odom_sub_ = nh.subscribe("odom_in", 100, &FusionNodelet::odomCb, this);
  status_timer_ = pnh.createTimer(ros::Duration(1.0 / options_.status_rate),
                                  &FusionNodelet::statusTimerCb, this);
  NODELET_INFO("fusion: estimator %s, frames %s -> %s -> %s", estimator_->name().c_str(),
               options_.map_frame.c_str(), options_.odom_frame.c_str(), options_.base_frame.c_str());
}

void FusionNodelet::reject(const std::string& key, const std::string& why) {
  rejections_[key] = why;
  ++rejection_counts_[key];
  NODELET_WARN_THROTTLE(5.0, "fusion: %s (dropped)", why.c_str());
}

bool FusionNodelet::imuRotation(const std::string& frame, Eigen::Matrix3d& R) {
  if (frame.empty() || frame == options_.base_frame) {
    R.setIdentity();
    return true;
  }
  auto it = imu_rotations_.find(frame);
  if (it != imu_rotations_.end()) {
    R = it->second;
    return true;
  }
  try {
    const auto tf = tf_buffer_->lookupTransform(options_.base_frame, frame, ros::Time(0));
    R = conversions::fromMsg(tf.transform).linear();
    imu_rotations_[frame] = R;
    return true;
  } catch (const tf2::TransformException& e) {
    reject("imu_frame", "no transform " + options_.base_frame + " <- " + frame + ": " + e.what());
    return false;
  }
}

void FusionNodelet::imuCb(const sensor_msgs::Imu::ConstPtr& msg) {
  Eigen::Matrix3d R;
  if (!imuRotation(msg->header.frame_id, R)) return;
  core::ImuSample s = conversions::fromMsg(*msg);
  s.gyro = R * s.gyro;
  s.accel = R * s.accel;  // lever-arm terms neglected (small for rigid rigs near base_link)
  std::lock_guard<std::mutex> lock(mutex_);
  std::string why;
  if (!estimator_->addImu(s, &why)) {
    reject("imu_input", why);
    return;
  }
  publishState(msg->header.stamp);
}

void FusionNodelet::measurementCb(const dynamic_fusion_slam::SensorMeasurement::ConstPtr& msg) {
  const ros::Time arrival = ros::Time::now();
  const core::SensorMeasurement m = conversions::fromMsg(*msg);
  std::lock_guard<std::mutex> lock(mutex_);
  std::string why;
  if (!estimator_->addMeasurement(m, &why)) {
    reject(m.sensor_id + "_input", why);
    return;
  }
  arrivals_[{m.sensor_id, m.t_end}] = arrival;  // until its solve record is counted
  publishState(msg->header.stamp);
}

void FusionNodelet::odomCb(const nav_msgs::Odometry::ConstPtr& msg) {
  if (!last_odom_) {
    last_odom_ = msg;
    return;
  }
  if (msg->header.stamp <= last_odom_->header.stamp) {
    reject(options_.odom_sensor_id + "_timestamp", "odom_in stamp not increasing");
    return;
  }
  const core::SensorMeasurement m =
      conversions::relativeFromOdometry(*last_odom_, *msg, options_.odom_sensor_id);
  last_odom_ = msg;
  std::lock_guard<std::mutex> lock(mutex_);
  std::string why;
  if (!estimator_->addMeasurement(m, &why)) {
    reject(options_.odom_sensor_id + "_input", why);
    return;
  }
  publishState(msg->header.stamp);
}

void FusionNodelet::publishState(const ros::Time& input_stamp) {
  if (!estimator_->hasState()) return;
  const core::NavState s = estimator_->state();
  if (!s.pose.matrix().allFinite()) return;  // never publish a NaN
  // The state is at the newest IMU time, which is usually later than the stamp of the
  // measurement that triggered this call: stamp with the state's own time.
  ros::Time stamp = input_stamp;
  if (std::isfinite(s.t) && s.t > 0.0 && s.t < 4e9) stamp = ros::Time(s.t);
  // One odometry and TF per state time (tf2 refuses repeated stamps): a measurement fused at
  // the time already published shows in the next IMU step's output.
  if (stamp <= last_stamp_) return;
  last_stamp_ = stamp;
  auto odom = boost::make_shared<nav_msgs::Odometry>(conversions::toOdometryMsg(
      s, estimator_->poseCovariance(), options_.odom_frame, options_.base_frame));
  odom->header.stamp = stamp;
  if (trajectory_.empty() || s.t > trajectory_.back().t) trajectory_.push_back({s.t, s.pose});
  if (options_.publish_tf) {
    geometry_msgs::TransformStamped odom_base;
    odom_base.header = odom->header;
    odom_base.child_frame_id = options_.base_frame;
    odom_base.transform = conversions::toTransformMsg(s.pose);
    geometry_msgs::TransformStamped map_odom;
    map_odom.header.stamp = stamp;
    map_odom.header.frame_id = options_.map_frame;
    map_odom.child_frame_id = options_.odom_frame;
    map_odom.transform.rotation.w = 1.0;  // no loop closure yet: map and odom coincide
    tf_broadcaster_->sendTransform({map_odom, odom_base});
  }
  const bool far_enough =
      path_.poses.empty() ||
      (s.pose.translation() - Eigen::Vector3d(path_.poses.back().pose.position.x,
                                              path_.poses.back().pose.position.y,
                                              path_.poses.back().pose.position.z))
              .norm() >= options_.path_min_spacing;
  if (far_enough) {
    geometry_msgs::PoseStamped p;
    p.header.stamp = stamp;
    p.header.frame_id = options_.map_frame;
    p.pose = odom->pose.pose;
    path_.poses.push_back(p);
    if (static_cast<int>(path_.poses.size()) > options_.path_max_poses) {
      path_.poses.erase(path_.poses.begin(), path_.poses.begin() + path_.poses.size() / 2);
    }
  }
  odom_pub_.publish(odom);
  odom_freq_->tick();
  recordLatencies();
}

void FusionNodelet::recordLatencies() {
  const auto* sw = dynamic_cast<const core::SlidingWindowEstimator*>(estimator_.get());
  if (!sw) return;
  // In processing order (a LiDAR sweep is processed after camera frames stamped later).
  const std::vector<core::SolveRecord>& rec = sw->solveRecords();
  const long fresh = std::min<long>(sw->solveCount() - latency_records_done_, static_cast<long>(rec.size()));
  latency_records_done_ = sw->solveCount();
  const double now = ros::Time::now().toSec();
  for (std::size_t k = rec.size() - static_cast<std::size_t>(std::max<long>(fresh, 0)); k < rec.size(); ++k) {
    const double ms = (now - rec[k].t) * 1e3;
    if (!std::isfinite(ms) || ms < 0.0) continue;
    latencies_ms_.push_back(ms);
    std::deque<double>& d = sensor_latencies_ms_[rec[k].sensor_id];
    d.push_back(ms);
    while (d.size() > latency_window_) d.pop_front();
    const auto it = arrivals_.find({rec[k].sensor_id, rec[k].t});
    if (it != arrivals_.end()) {
      frontend_latencies_ms_.push_back((it->second.toSec() - rec[k].t) * 1e3);
      fusion_latencies_ms_.push_back((now - it->second.toSec()) * 1e3);
      arrivals_.erase(it);
    }
  }
  // Arrivals of measurements the estimator dropped or merged never meet a record: keep the
  // newest few hundred only.
  while (arrivals_.size() > 500) {
    auto oldest = std::min_element(arrivals_.begin(), arrivals_.end(),
                                   [](const auto& a, const auto& b) { return a.first.second < b.first.second; });
    arrivals_.erase(oldest);
  }
  while (latencies_ms_.size() > latency_window_) latencies_ms_.pop_front();
  while (frontend_latencies_ms_.size() > latency_window_) frontend_latencies_ms_.pop_front();
  while (fusion_latencies_ms_.size() > latency_window_) fusion_latencies_ms_.pop_front();
}

void FusionNodelet::statusTimerCb(const ros::TimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  const core::FusionStatus st = estimator_->status();
  if (weights_pub_.getNumSubscribers() > 0) {
    weights_pub_.publish(boost::make_shared<SensorWeights>(
        conversions::toWeightsMsg(st, options_.base_frame)));
  }
  if (health_pub_.getNumSubscribers() > 0) {
    health_pub_.publish(
        boost::make_shared<SensorHealth>(conversions::toHealthMsg(st, options_.base_frame)));
  }
  if (path_pub_.getNumSubscribers() > 0 && !path_.poses.empty()) {
    path_.header.stamp = path_.poses.back().header.stamp;
    path_pub_.publish(boost::make_shared<nav_msgs::Path>(path_));
  }
  updater_->update();
}

void FusionNodelet::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const core::FusionStatus st = estimator_->status();
  stat.summary(diagnostic_msgs::DiagnosticStatus::OK, estimator_->hasState() ? "tracking" : "initialising");
  stat.add("estimator", estimator_->name());
  stat.add("mode", core::fusionModeName(st.mode));
  const std::string alerts = core::statusAlerts(st);
  if (!alerts.empty()) stat.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN, alerts);
  for (const auto& s : st.sensors) {
    stat.addf(s.sensor_id + "_weight", "%.3f", s.weight);
    stat.add(s.sensor_id + "_state", core::sensorStateName(s.state));
    stat.addf(s.sensor_id + "_score", "%.3f", s.score);
    stat.addf(s.sensor_id + "_health", "%.3f", s.health);
    stat.addf(s.sensor_id + "_accepted", "%d", s.accepted);
    stat.addf(s.sensor_id + "_rejected", "%d", s.rejected);
  }
  // Stamp to published odometry (ROS time), all measurements and per sensor.
  const auto latency = [&stat](const std::string& prefix, const std::deque<double>& d) {
    if (d.empty()) return;
    const core::LatencySummary s = core::summarise(std::vector<double>(d.begin(), d.end()));
    stat.addf(prefix + "samples", "%zu", s.count);
    stat.addf(prefix + "mean_ms", "%.2f", s.mean);
    stat.addf(prefix + "median_ms", "%.2f", s.median);
    stat.addf(prefix + "p99_ms", "%.2f", s.p99);
    stat.addf(prefix + "max_ms", "%.2f", s.max);
  };
  latency("latency_", latencies_ms_);
  latency("latency_frontend_", frontend_latencies_ms_);
  latency("latency_fusion_", fusion_latencies_ms_);
  for (const auto& kv : sensor_latencies_ms_) latency(kv.first + "_latency_", kv.second);
  for (const auto& r : rejections_) {
    stat.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN, "inputs dropped");
    stat.add(r.first, std::to_string(rejection_counts_[r.first]) + " dropped, last: " + r.second);
  }
}

void FusionNodelet::reconfigureCb(dynamic_fusion_slam::FusionConfig& config, uint32_t) {
  // Clean the values the way the core expects them, then hand them to the adaptive estimator
  // (the dead-reckoning baselines have no adaptive parameters).
  if (config.gamma_min > config.gamma_max) std::swap(config.gamma_min, config.gamma_max);
  config.gamma = std::min(std::max(config.gamma, config.gamma_min), config.gamma_max);
  if (config.failed_threshold < config.degraded_threshold) {
    config.failed_threshold = config.degraded_threshold;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  config_ = config;
  if (auto* sw = dynamic_cast<core::SlidingWindowEstimator*>(estimator_.get())) {
    sw->setAdaptiveOptions(adaptiveFromConfig(config));
    NODELET_INFO("fusion: adaptive parameters updated (%s)", sw->name().c_str());
  }
}

bool FusionNodelet::saveTrajectoryCb(SaveTrajectory::Request& req, SaveTrajectory::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string path = req.path.empty() ? options_.trajectory_file : req.path;
  std::string error;
  res.success = core::eval::writeTumFile(path, trajectory_, &error,
                                         "dynamic_fusion_slam " + estimator_->name());
  res.poses = static_cast<int>(trajectory_.size());
  res.message = res.success ? "wrote " + path : error;
  return true;
}

}  // namespace dynamic_fusion_slam

PLUGINLIB_EXPORT_CLASS(dynamic_fusion_slam::FusionNodelet, nodelet::Nodelet)
