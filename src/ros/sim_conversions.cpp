#include "dynamic_fusion_slam/ros/sim_conversions.h"

#include <sensor_msgs/image_encodings.h>

#include <cstring>
#include <stdexcept>

namespace dynamic_fusion_slam {
namespace sim_conversions {

namespace {

geometry_msgs::Pose poseMsg(const core::Pose3& T) {
  geometry_msgs::Pose p;
  const Eigen::Quaterniond q(T.linear());
  p.position.x = T.translation().x();
  p.position.y = T.translation().y();
  p.position.z = T.translation().z();
  p.orientation.x = q.x();
  p.orientation.y = q.y();
  p.orientation.z = q.z();
  p.orientation.w = q.w();
  return p;
}

geometry_msgs::TransformStamped transformMsg(const core::Pose3& T, const ros::Time& stamp, const std::string& parent,
                                             const std::string& child) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  const Eigen::Quaterniond q(T.linear());
  t.transform.translation.x = T.translation().x();
  t.transform.translation.y = T.translation().y();
  t.transform.translation.z = T.translation().z();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

sensor_msgs::PointField field(const std::string& name, std::uint32_t offset, std::uint8_t type) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

void copyCov(const core::Mat6& c, boost::array<double, 36>& out) {
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) out[r * 6 + k] = c(r, k);
}

}  // namespace

ros::Time toStamp(double t_sim, double epoch) {
  const double t = epoch + t_sim;
  return ros::Time(t > 0.0 ? t : 0.0);
}

sensor_msgs::Imu toImuMsg(const core::ImuSample& s, double epoch, const std::string& frame, double gyro_sigma,
                          double accel_sigma) {
  sensor_msgs::Imu m;
  m.header.stamp = toStamp(s.t, epoch);
  m.header.frame_id = frame;
  m.orientation.w = 1.0;
  m.orientation_covariance[0] = -1.0;
  m.angular_velocity.x = s.gyro.x();
  m.angular_velocity.y = s.gyro.y();
  m.angular_velocity.z = s.gyro.z();
  m.linear_acceleration.x = s.accel.x();
  m.linear_acceleration.y = s.accel.y();
  m.linear_acceleration.z = s.accel.z();
  for (int i = 0; i < 3; ++i) {
    m.angular_velocity_covariance[i * 4] = gyro_sigma * gyro_sigma;
    m.linear_acceleration_covariance[i * 4] = accel_sigma * accel_sigma;
  }
  return m;
}

sensor_msgs::PointCloud2 toPointCloud2(const core::sim::LidarScan& scan, double epoch, const std::string& frame) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = toStamp(scan.stamp, epoch);
  m.header.frame_id = frame;
  m.height = 1;
  m.width = static_cast<std::uint32_t>(scan.points.size());
  m.fields = {field("x", 0, sensor_msgs::PointField::FLOAT32), field("y", 4, sensor_msgs::PointField::FLOAT32),
              field("z", 8, sensor_msgs::PointField::FLOAT32), field("intensity", 12, sensor_msgs::PointField::FLOAT32),
              field("ring", 16, sensor_msgs::PointField::UINT16), field("time", 20, sensor_msgs::PointField::FLOAT32)};
  m.is_bigendian = false;
  m.point_step = 24;
  m.row_step = m.point_step * m.width;
  m.is_dense = true;
  m.data.assign(m.row_step, 0);
  std::uint8_t* d = m.data.data();
  for (const core::sim::LidarPoint& p : scan.points) {
    std::memcpy(d + 0, &p.x, 4);
    std::memcpy(d + 4, &p.y, 4);
    std::memcpy(d + 8, &p.z, 4);
    std::memcpy(d + 12, &p.intensity, 4);
    std::memcpy(d + 16, &p.ring, 2);
    std::memcpy(d + 20, &p.time, 4);
    d += m.point_step;
  }
  return m;
}

core::sim::LidarScan fromPointCloud2(const sensor_msgs::PointCloud2& msg, double epoch) {
  core::sim::LidarScan out;
  out.stamp = msg.header.stamp.toSec() - epoch;
  int off[6] = {-1, -1, -1, -1, -1, -1};
  const char* names[6] = {"x", "y", "z", "intensity", "ring", "time"};
  for (const sensor_msgs::PointField& f : msg.fields)
    for (int k = 0; k < 6; ++k)
      if (f.name == names[k]) off[k] = static_cast<int>(f.offset);
  if (off[0] < 0 || off[1] < 0 || off[2] < 0) return out;
  const std::size_t n = static_cast<std::size_t>(msg.width) * msg.height;
  if (msg.point_step == 0 || msg.data.size() < n * msg.point_step) return out;
  out.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* d = msg.data.data() + i * msg.point_step;
    core::sim::LidarPoint& p = out.points[i];
    std::memcpy(&p.x, d + off[0], 4);
    std::memcpy(&p.y, d + off[1], 4);
    std::memcpy(&p.z, d + off[2], 4);
    if (off[3] >= 0) std::memcpy(&p.intensity, d + off[3], 4);
    if (off[4] >= 0) std::memcpy(&p.ring, d + off[4], 2);
    if (off[5] >= 0) std::memcpy(&p.time, d + off[5], 4);
  }
  return out;
}

sensor_msgs::Image toImageMsg(const cv::Mat& image, const ros::Time& stamp, const std::string& frame) {
  sensor_msgs::Image m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  if (image.type() == CV_8UC1) m.encoding = sensor_msgs::image_encodings::MONO8;
  else if (image.type() == CV_32FC1) m.encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  else throw std::invalid_argument("toImageMsg: only CV_8UC1 and CV_32FC1 images");
  m.height = static_cast<std::uint32_t>(image.rows);
  m.width = static_cast<std::uint32_t>(image.cols);
  m.is_bigendian = false;
  m.step = static_cast<std::uint32_t>(image.cols * image.elemSize());
  m.data.resize(static_cast<std::size_t>(m.step) * m.height);
  for (int r = 0; r < image.rows; ++r) std::memcpy(m.data.data() + r * m.step, image.ptr(r), m.step);
  return m;
}

sensor_msgs::CameraInfo toCameraInfo(const core::sim::CameraIntrinsics& K, const ros::Time& stamp,
                                     const std::string& frame, bool right) {
  sensor_msgs::CameraInfo c;
  c.header.stamp = stamp;
  c.header.frame_id = frame;
  c.width = static_cast<std::uint32_t>(K.width);
  c.height = static_cast<std::uint32_t>(K.height);
  c.distortion_model = "plumb_bob";
  c.D.assign(5, 0.0);
  c.K = {K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0};
  c.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  c.P = {K.fx, 0.0, K.cx, right ? -K.fx * K.baseline : 0.0, 0.0, K.fy, K.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  return c;
}

nav_msgs::Odometry toOdometryMsg(const core::sim::WheelOdom& w, double epoch, const SimFrames& frames) {
  nav_msgs::Odometry m;
  m.header.stamp = toStamp(w.stamp, epoch);
  m.header.frame_id = frames.odom;
  m.child_frame_id = frames.base;
  m.pose.pose = poseMsg(w.T_odom_base);
  copyCov(w.pose_covariance, m.pose.covariance);
  m.twist.twist.linear.x = w.linear_velocity.x();
  m.twist.twist.linear.y = w.linear_velocity.y();
  m.twist.twist.linear.z = w.linear_velocity.z();
  m.twist.twist.angular.x = w.angular_velocity.x();
  m.twist.twist.angular.y = w.angular_velocity.y();
  m.twist.twist.angular.z = w.angular_velocity.z();
  copyCov(w.twist_covariance, m.twist.covariance);
  return m;
}

nav_msgs::Odometry toGroundTruthMsg(const core::NavState& s, double epoch, const SimFrames& frames) {
  nav_msgs::Odometry m;
  m.header.stamp = toStamp(s.t, epoch);
  m.header.frame_id = frames.map;
  m.child_frame_id = frames.base;
  m.pose.pose = poseMsg(s.pose);
  const core::Vec3 vb = s.pose.linear().transpose() * s.velocity;
  m.twist.twist.linear.x = vb.x();
  m.twist.twist.linear.y = vb.y();
  m.twist.twist.linear.z = vb.z();
  for (int i = 0; i < 6; ++i) {
    m.pose.covariance[i * 7] = 1e-12;
    m.twist.covariance[i * 7] = 1e-12;
  }
  return m;
}

tf2_msgs::TFMessage toStaticTf(const core::sim::SensorRig& rig, const ros::Time& stamp, const SimFrames& frames) {
  tf2_msgs::TFMessage m;
  m.transforms.push_back(transformMsg(rig.T_base_imu, stamp, frames.base, frames.imu));
  m.transforms.push_back(transformMsg(rig.T_base_lidar, stamp, frames.base, frames.lidar));
  m.transforms.push_back(transformMsg(rig.T_base_camera, stamp, frames.base, frames.camera_left));
  m.transforms.push_back(transformMsg(rig.T_base_camera_right(), stamp, frames.base, frames.camera_right));
  return m;
}

}  // namespace sim_conversions
}  // namespace dynamic_fusion_slam
