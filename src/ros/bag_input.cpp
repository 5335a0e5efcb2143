#include "dynamic_fusion_slam/ros/bag_input.h"

#include "dynamic_fusion_slam/core/fusion/input_checks.h"
#include "dynamic_fusion_slam/ros/conversions.h"

#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>

#include <stdexcept>

namespace dynamic_fusion_slam {

namespace {
/// base <- frame rotations from every /tf_static message (direct parent links only, composed
/// along the chain when the IMU is not a direct child of the base).
std::map<std::string, core::Pose3> staticTransforms(rosbag::Bag& bag) {
  std::map<std::string, std::pair<std::string, core::Pose3>> parent;  // child -> (parent, T)
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf_static"}));
  for (const auto& mi : view) {
    const auto tf = mi.instantiate<tf2_msgs::TFMessage>();
    if (!tf) continue;
    for (const auto& t : tf->transforms) {
      parent[t.child_frame_id] = {t.header.frame_id, conversions::fromMsg(t.transform)};
    }
  }
  std::map<std::string, core::Pose3> to_root;  // frame -> T_root_frame, root per chain
  for (const auto& kv : parent) {
    core::Pose3 T = core::Pose3::Identity();
    std::string f = kv.first;
    for (int depth = 0; depth < 32 && parent.count(f); ++depth) {
      T = parent[f].second * T;
      f = parent[f].first;
      to_root[kv.first + "@" + f] = T;
    }
  }
  return to_root;
}
}  // namespace

BagInputStats playBag(const std::string& bag_path, const BagInputOptions& o,
                      const BagInputSinks& sinks) {
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot open bag " + bag_path + ": " + e.what());
  }
  const auto extrinsics = staticTransforms(bag);
  BagInputStats stats;
  std::vector<std::string> topics{o.imu_topic, o.measurement_topic};
  if (o.use_odom) topics.push_back(o.odom_topic);
  rosbag::View all(bag);
  if (all.size() == 0) return stats;
  const ros::Time begin = all.getBeginTime() + ros::Duration(o.start);
  const ros::Time end = o.duration > 0.0 ? begin + ros::Duration(o.duration) : ros::TIME_MAX;
  rosbag::View view(bag, rosbag::TopicQuery(topics), begin, end);
  core::StampGuard stamps;
  nav_msgs::Odometry::ConstPtr last_odom;
  std::map<std::string, core::Mat3> rotations;
  for (const auto& mi : view) {
    if (mi.getTopic() == o.imu_topic) {
      const auto msg = mi.instantiate<sensor_msgs::Imu>();
      if (!msg) continue;
      const std::string& frame = msg->header.frame_id;
      core::Mat3 R = core::Mat3::Identity();
      if (!frame.empty() && frame != o.base_frame) {
        auto it = extrinsics.find(frame + "@" + o.base_frame);
        if (it == extrinsics.end()) {
          ++stats.dropped["imu_unknown_frame"];
          continue;
        }
        R = it->second.linear();
      }
      core::ImuSample s = conversions::fromMsg(*msg);
      s.gyro = R * s.gyro;
      s.accel = R * s.accel;
      ++stats.imu;
      if (sinks.imu) sinks.imu(s);
    } else if (mi.getTopic() == o.odom_topic) {
      const auto msg = mi.instantiate<nav_msgs::Odometry>();
      if (!msg) continue;
      if (stamps.accept("odom", msg->header.stamp.toSec()) != core::InputVerdict::Ok) {
        ++stats.dropped["odom_timestamp"];
        continue;
      }
      ++stats.odom;
      if (last_odom && sinks.measurement) {
        sinks.measurement(conversions::relativeFromOdometry(*last_odom, *msg, o.odom_sensor_id));
      }
      last_odom = msg;
    } else {
      const auto msg = mi.instantiate<dynamic_fusion_slam::SensorMeasurement>();
      if (!msg) continue;
      ++stats.measurements;
      if (sinks.measurement) sinks.measurement(conversions::fromMsg(*msg));
    }
  }
  return stats;
}

}  // namespace dynamic_fusion_slam
