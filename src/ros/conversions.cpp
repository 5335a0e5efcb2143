#include "dynamic_fusion_slam/ros/conversions.h"

#include "dynamic_fusion_slam/core/fusion/odometry_increment.h"

#include <cmath>

namespace dynamic_fusion_slam {
namespace conversions {

using core::Mat6;
using core::Pose3;
using core::Vec3;

double toSec(const ros::Time& t) { return t.toSec(); }

ros::Time toRosTime(double t) {
  ros::Time r;
  if (!(t >= 0.0) || !std::isfinite(t)) return r;
  const double sec = std::floor(t);
  uint32_t nsec = static_cast<uint32_t>(std::llround((t - sec) * 1e9));
  uint32_t s = static_cast<uint32_t>(sec);
  if (nsec >= 1000000000u) {
    nsec -= 1000000000u;
    ++s;
  }
  return ros::Time(s, nsec);
}

Pose3 fromMsg(const geometry_msgs::Pose& msg) {
  Eigen::Quaterniond q(msg.orientation.w, msg.orientation.x, msg.orientation.y,
                       msg.orientation.z);
  Pose3 p = Pose3::Identity();
  const double n = q.norm();
  p.linear() = (n > 0.0 && std::isfinite(n)) ? q.normalized().toRotationMatrix()
                                              : Eigen::Matrix3d::Constant(NAN);
  p.translation() = Vec3(msg.position.x, msg.position.y, msg.position.z);
  return p;
}

geometry_msgs::Pose toPoseMsg(const Pose3& pose) {
  geometry_msgs::Pose msg;
  const Eigen::Quaterniond q(pose.linear());
  msg.orientation.w = q.w();
  msg.orientation.x = q.x();
  msg.orientation.y = q.y();
  msg.orientation.z = q.z();
  msg.position.x = pose.translation().x();
  msg.position.y = pose.translation().y();
  msg.position.z = pose.translation().z();
  return msg;
}

Pose3 fromMsg(const geometry_msgs::Transform& msg) {
  geometry_msgs::Pose p;
  p.orientation = msg.rotation;
  p.position.x = msg.translation.x;
  p.position.y = msg.translation.y;
  p.position.z = msg.translation.z;
  return fromMsg(p);
}

geometry_msgs::Transform toTransformMsg(const Pose3& pose) {
  const geometry_msgs::Pose p = toPoseMsg(pose);
  geometry_msgs::Transform t;
  t.rotation = p.orientation;
  t.translation.x = p.position.x;
  t.translation.y = p.position.y;
  t.translation.z = p.position.z;
  return t;
}

Mat6 covarianceFromMsg(const boost::array<double, 36>& cov) {
  Mat6 m;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) m(r, c) = cov[6 * r + c];
  }
  return m;
}

boost::array<double, 36> covarianceToMsg(const Mat6& cov) {
  boost::array<double, 36> out;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) out[6 * r + c] = cov(r, c);
  }
  return out;
}

core::ImuSample fromMsg(const sensor_msgs::Imu& msg) {
  core::ImuSample s;
  s.t = toSec(msg.header.stamp);
  s.gyro = Vec3(msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z);
  s.accel = Vec3(msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z);
  return s;
}

core::SensorMeasurement fromMsg(const dynamic_fusion_slam::SensorMeasurement& msg) {
  core::SensorMeasurement m;
  m.sensor_id = msg.sensor_id;
  m.kind = msg.kind <= 4 ? static_cast<core::SensorKind>(msg.kind) : core::SensorKind::Odometry;
  m.t_start = toSec(msg.t_start);
  m.t_end = toSec(msg.t_end);
  m.absolute = msg.absolute;
  m.valid = msg.valid && msg.kind <= 4;
  m.pose = fromMsg(msg.pose.pose);
  m.covariance = covarianceFromMsg(msg.pose.covariance);
  const auto& q = msg.quality;
  auto& o = m.quality;
  o.feature_count = q.feature_count;
  o.tracked_count = q.tracked_count;
  o.inlier_ratio = q.inlier_ratio;
  o.residual_rms = q.residual_rms;
  for (int i = 0; i < 6; ++i) o.hessian_eigenvalues[i] = q.hessian_eigenvalues[i];
  o.degeneracy = q.degeneracy;
  o.degenerate_direction =
      Vec3(q.degenerate_direction.x, q.degenerate_direction.y, q.degenerate_direction.z);
  o.entropy = q.entropy;
  o.illumination_mean = q.illumination_mean;
  o.illumination_change = q.illumination_change;
  o.blur = q.blur;
  o.coverage = q.coverage;
  o.frozen = q.frozen;
  o.dropout_count = q.dropout_count;
  o.saturated_share = q.saturated_share;
  return m;
}

dynamic_fusion_slam::SensorMeasurement toMsg(const core::SensorMeasurement& m,
                                             const std::string& frame_id) {
  dynamic_fusion_slam::SensorMeasurement msg;
  msg.header.stamp = toRosTime(m.t_end);
  msg.header.frame_id = frame_id;
  msg.sensor_id = m.sensor_id;
  msg.kind = static_cast<uint8_t>(m.kind);
  msg.t_start = toRosTime(m.t_start);
  msg.t_end = toRosTime(m.t_end);
  msg.absolute = m.absolute;
  msg.valid = m.valid;
  msg.pose.pose = toPoseMsg(m.pose);
  msg.pose.covariance = covarianceToMsg(m.covariance);
  const auto& o = m.quality;
  auto& q = msg.quality;
  q.feature_count = o.feature_count;
  q.tracked_count = o.tracked_count;
  q.inlier_ratio = o.inlier_ratio;
  q.residual_rms = o.residual_rms;
  for (int i = 0; i < 6; ++i) q.hessian_eigenvalues[i] = o.hessian_eigenvalues[i];
  q.degeneracy = o.degeneracy;
  q.degenerate_direction.x = o.degenerate_direction.x();
  q.degenerate_direction.y = o.degenerate_direction.y();
  q.degenerate_direction.z = o.degenerate_direction.z();
  q.entropy = o.entropy;
  q.illumination_mean = o.illumination_mean;
  q.illumination_change = o.illumination_change;
  q.blur = o.blur;
  q.coverage = o.coverage;
  q.frozen = o.frozen;
  q.dropout_count = o.dropout_count;
  q.saturated_share = o.saturated_share;
  return msg;
}

core::SensorMeasurement relativeFromOdometry(const nav_msgs::Odometry& previous,
                                             const nav_msgs::Odometry& current,
                                             const std::string& sensor_id) {
  core::OdometryReading a, b;
  a.t = toSec(previous.header.stamp);
  a.pose = fromMsg(previous.pose.pose);
  a.covariance = covarianceFromMsg(previous.pose.covariance);
  b.t = toSec(current.header.stamp);
  b.pose = fromMsg(current.pose.pose);
  b.covariance = covarianceFromMsg(current.pose.covariance);
  return core::odometryIncrement(a, b, sensor_id);
}

dynamic_fusion_slam::SensorWeights toWeightsMsg(const core::FusionStatus& status,
                                                const std::string& frame_id) {
  dynamic_fusion_slam::SensorWeights msg;
  msg.header.stamp = toRosTime(status.t);
  msg.header.frame_id = frame_id;
  for (const auto& s : status.sensors) {
    dynamic_fusion_slam::SensorWeight w;
    w.sensor_id = s.sensor_id;
    w.weight = s.weight;
    w.score = s.score;
    w.score_mahalanobis = s.score_mahalanobis;
    w.score_entropy = s.score_entropy;
    w.score_failure = s.score_failure;
    w.mutual_information = s.mutual_information;
    w.mutual_information_floor = s.mutual_information_floor;
    w.complexity_beta = s.complexity_beta;
    w.gated = s.gated;
    msg.sensors.push_back(w);
  }
  return msg;
}

dynamic_fusion_slam::SensorHealth toHealthMsg(const core::FusionStatus& status,
                                              const std::string& frame_id) {
  dynamic_fusion_slam::SensorHealth msg;
  msg.header.stamp = toRosTime(status.t);
  msg.header.frame_id = frame_id;
  msg.mode = static_cast<uint8_t>(status.mode);
  for (const auto& s : status.sensors) {
    dynamic_fusion_slam::SensorHealthStatus h;
    h.sensor_id = s.sensor_id;
    h.state = static_cast<uint8_t>(s.state);
    h.health = s.health;
    h.std_term = s.std_term;
    h.innovation_rate_term = s.innovation_rate_term;
    h.dropout_term = s.dropout_term;
    h.dropouts = s.dropouts;
    h.last_stamp_age = s.last_stamp >= 0.0 ? status.t - s.last_stamp : -1.0;
    msg.sensors.push_back(h);
  }
  return msg;
}

nav_msgs::Odometry toOdometryMsg(const core::NavState& state, const Mat6& covariance,
                                 const std::string& world_frame, const std::string& body_frame) {
  nav_msgs::Odometry msg;
  msg.header.stamp = toRosTime(state.t);
  msg.header.frame_id = world_frame;
  msg.child_frame_id = body_frame;
  msg.pose.pose = toPoseMsg(state.pose);
  msg.pose.covariance = covarianceToMsg(covariance);
  const Vec3 v_body = state.pose.linear().transpose() * state.velocity;
  msg.twist.twist.linear.x = v_body.x();
  msg.twist.twist.linear.y = v_body.y();
  msg.twist.twist.linear.z = v_body.z();
  return msg;
}

}  // namespace conversions
}  // namespace dynamic_fusion_slam
