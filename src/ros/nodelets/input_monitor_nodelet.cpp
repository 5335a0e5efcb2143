/**
 * @file input_monitor_nodelet.cpp
 * @brief Watches every input topic of the system and reports it on /diagnostics: message
 * count and rate, frame id against the expected one, stamps that do not increase, and
 * messages whose content is unusable (NaN, empty, wrong encoding). One status per topic named
 * "input <topic>"; the values are keys the rostests read.
 */
#include <diagnostic_updater/diagnostic_updater.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {

namespace {
struct TopicStats {
  std::string type;
  std::string expected_frame;
  std::string last_frame;
  long count = 0;
  long bad_frame = 0;
  long non_increasing = 0;
  long bad_content = 0;
  double first_stamp = -1.0;
  double last_stamp = -1.0;
};
}  // namespace

class InputMonitorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override;
  template <class M>
  void watch(const std::string& topic, const std::string& frame_param, const std::string& def);
  template <class M>
  void onMessage(const std::string& topic, const boost::shared_ptr<const M>& msg);
  void record(const std::string& topic, const std::string& frame, const ros::Time& stamp, bool ok);
  void diagnose(const std::string& topic, diagnostic_updater::DiagnosticStatusWrapper& s);
  void timerCb(const ros::TimerEvent&) { updater_->update(); }

  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::vector<ros::Subscriber> subs_;
  std::map<std::string, TopicStats> stats_;
  std::mutex mutex_;
  ros::Timer timer_;
};

namespace {
bool contentOk(const sensor_msgs::Imu& m) {
  return std::isfinite(m.angular_velocity.x) && std::isfinite(m.angular_velocity.y) &&
         std::isfinite(m.angular_velocity.z) && std::isfinite(m.linear_acceleration.x) &&
         std::isfinite(m.linear_acceleration.y) && std::isfinite(m.linear_acceleration.z);
}
bool contentOk(const sensor_msgs::PointCloud2& m) {
  return m.width * m.height > 0 && m.data.size() >= static_cast<size_t>(m.row_step) * m.height;
}
bool contentOk(const sensor_msgs::Image& m) {
  return m.width > 0 && m.height > 0 && !m.encoding.empty() &&
         m.data.size() >= static_cast<size_t>(m.step) * m.height;
}
bool contentOk(const sensor_msgs::CameraInfo& m) { return m.K[0] > 0.0 && m.width > 0; }
bool contentOk(const nav_msgs::Odometry& m) {
  return std::isfinite(m.pose.pose.position.x) && std::isfinite(m.pose.pose.orientation.w);
}
}  // namespace

void InputMonitorNodelet::onInit() {
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  updater_ = std::make_unique<diagnostic_updater::Updater>(getNodeHandle(), pnh, getName());
  updater_->setHardwareID("dynamic_fusion_slam_inputs");
  bool imu = true, lidar = true, stereo = true, rgbd = false, odom = true;
  pnh.param("imu", imu, imu);
  pnh.param("lidar", lidar, lidar);
  pnh.param("stereo", stereo, stereo);
  pnh.param("rgbd", rgbd, rgbd);
  pnh.param("odom", odom, odom);
  if (imu) watch<sensor_msgs::Imu>("imu/data", "imu_frame", "imu_link");
  if (lidar) watch<sensor_msgs::PointCloud2>("points_raw", "lidar_frame", "lidar_link");
  if (stereo) {
    watch<sensor_msgs::Image>("stereo/left/image_raw", "left_frame", "camera_left_optical");
    watch<sensor_msgs::Image>("stereo/right/image_raw", "right_frame", "camera_right_optical");
    watch<sensor_msgs::CameraInfo>("stereo/left/camera_info", "left_frame", "camera_left_optical");
    watch<sensor_msgs::CameraInfo>("stereo/right/camera_info", "right_frame", "camera_right_optical");
  }
  if (rgbd) {
    watch<sensor_msgs::Image>("rgbd/image", "rgbd_frame", "camera_left_optical");
    watch<sensor_msgs::Image>("rgbd/depth", "rgbd_frame", "camera_left_optical");
    watch<sensor_msgs::CameraInfo>("rgbd/camera_info", "rgbd_frame", "camera_left_optical");
  }
  if (odom) watch<nav_msgs::Odometry>("odom_in", "odom_frame", "odom");
  double period = 1.0;
  pnh.param("diagnostic_period", period, period);
  timer_ = pnh.createTimer(ros::Duration(std::max(0.05, period)), &InputMonitorNodelet::timerCb, this);
}

template <class M>
void InputMonitorNodelet::watch(const std::string& topic, const std::string& frame_param,
                                const std::string& def) {
  std::string frame;
  getPrivateNodeHandle().param(frame_param, frame, def);
  TopicStats& st = stats_[topic];
  st.type = ros::message_traits::datatype<M>();
  st.expected_frame = frame;
  boost::function<void(const boost::shared_ptr<const M>&)> cb =
      [this, topic](const boost::shared_ptr<const M>& msg) { onMessage<M>(topic, msg); };
  subs_.push_back(getNodeHandle().subscribe<M>(topic, 50, cb));
  updater_->add("input " + getNodeHandle().resolveName(topic),
                boost::bind(&InputMonitorNodelet::diagnose, this, topic, boost::placeholders::_1));
}

template <class M>
void InputMonitorNodelet::onMessage(const std::string& topic, const boost::shared_ptr<const M>& msg) {
  record(topic, msg->header.frame_id, msg->header.stamp, contentOk(*msg));
}

void InputMonitorNodelet::record(const std::string& topic, const std::string& frame,
                                 const ros::Time& stamp, bool ok) {
  std::lock_guard<std::mutex> lock(mutex_);
  TopicStats& st = stats_[topic];
  const double t = stamp.toSec();
  ++st.count;
  st.last_frame = frame;
  if (frame != st.expected_frame) ++st.bad_frame;
  if (st.last_stamp >= 0.0 && t <= st.last_stamp) {
    ++st.non_increasing;
    NODELET_WARN_THROTTLE(5.0, "input %s: stamp %.6f does not increase", topic.c_str(), t);
  } else {
    if (st.first_stamp < 0.0) st.first_stamp = t;
    st.last_stamp = t;
  }
  if (!ok) {
    ++st.bad_content;
    NODELET_WARN_THROTTLE(5.0, "input %s: unusable message content", topic.c_str());
  }
}

void InputMonitorNodelet::diagnose(const std::string& topic,
                                   diagnostic_updater::DiagnosticStatusWrapper& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  const TopicStats& st = stats_[topic];
  const double span = st.last_stamp - st.first_stamp;
  const double rate = (st.count > 1 && span > 0.0) ? (st.count - 1 - st.non_increasing) / span : 0.0;
  if (st.count == 0) {
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no messages");
  } else if (st.bad_frame > 0 || st.non_increasing > 0 || st.bad_content > 0) {
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "bad input seen");
  } else {
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
  }
  s.add("type", st.type);
  s.add("expected_frame", st.expected_frame);
  s.add("frame", st.last_frame);
  s.addf("count", "%ld", st.count);
  s.addf("rate", "%.3f", rate);
  s.addf("bad_frame", "%ld", st.bad_frame);
  s.addf("timestamp_not_increasing", "%ld", st.non_increasing);
  s.addf("bad_content", "%ld", st.bad_content);
}

}  // namespace dynamic_fusion_slam

PLUGINLIB_EXPORT_CLASS(dynamic_fusion_slam::InputMonitorNodelet, nodelet::Nodelet)
