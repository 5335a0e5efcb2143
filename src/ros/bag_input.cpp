#include "dynamic_fusion_slam/ros/bag_input.h"

#include "dynamic_fusion_slam/core/fusion/input_checks.h"
#include "dynamic_fusion_slam/ros/conversions.h"
#include "dynamic_fusion_slam/ros/lidar_conversions.h"
#include "dynamic_fusion_slam/ros/visual_conversions.h"

#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <deque>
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
/// First valid camera_info per topic.
std::map<std::string, core::visual::CameraCalibration> firstCalibrations(
    rosbag::Bag& bag, const std::vector<std::string>& topics,
    std::map<std::string, std::string>* frames) {
  std::map<std::string, core::visual::CameraCalibration> out;
  rosbag::View view(bag, rosbag::TopicQuery(topics));
  for (const auto& mi : view) {
    if (out.count(mi.getTopic())) continue;
    const auto msg = mi.instantiate<sensor_msgs::CameraInfo>();
    core::visual::CameraCalibration c;
    if (!msg || !conversions::calibrationFromMsg(*msg, &c).empty()) continue;
    out[mi.getTopic()] = c;
    (*frames)[mi.getTopic()] = msg->header.frame_id;
    if (out.size() == topics.size()) break;
  }
  return out;
}

/// The transform root <- frame if known.
bool extrinsic(const std::map<std::string, core::Pose3>& to_root, const std::string& frame,
               const std::string& root, core::Pose3* T) {
  if (frame == root) {
    *T = core::Pose3::Identity();
    return true;
  }
  const auto it = to_root.find(frame + "@" + root);
  if (it == to_root.end()) return false;
  *T = it->second;
  return true;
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
  if (!o.visual.empty() && o.visual != "stereo" && o.visual != "rgbd") {
    throw std::runtime_error("visual input '" + o.visual + "' is not stereo or rgbd");
  }
  const bool rgbd = o.visual == "rgbd";
  const std::string image_a = rgbd ? o.rgbd_image_topic : o.stereo_left_topic;
  const std::string image_b = rgbd ? o.rgbd_depth_topic : o.stereo_right_topic;
  bool visual_on = false;
  if (!o.visual.empty()) {
    std::vector<std::string> info_topics{rgbd ? o.rgbd_info_topic : o.stereo_left_info_topic};
    if (!rgbd) info_topics.push_back(o.stereo_right_info_topic);
    std::map<std::string, std::string> frames;
    const auto calibs = firstCalibrations(bag, info_topics, &frames);
    if (calibs.size() != info_topics.size()) {
      throw std::runtime_error("bag " + bag_path + " has no valid camera_info on " + info_topics[0] +
                               (rgbd ? "" : " / " + info_topics[1]));
    }
    VisualCameraSetup setup;
    setup.rgbd = rgbd;
    setup.left = calibs.at(info_topics[0]);
    const std::string left_frame = frames[info_topics[0]];
    if (!extrinsic(extrinsics, left_frame, o.base_frame, &setup.T_base_camera)) {
      throw std::runtime_error("no /tf_static transform " + o.base_frame + " <- " + left_frame);
    }
    if (!rgbd) {
      setup.right = calibs.at(info_topics[1]);
      core::Pose3 T_base_right;
      setup.have_T_right_left =
          extrinsic(extrinsics, frames[info_topics[1]], o.base_frame, &T_base_right);
      if (setup.have_T_right_left) setup.T_right_left = T_base_right.inverse() * setup.T_base_camera;
    }
    visual_on = sinks.visual_setup ? sinks.visual_setup(setup) : true;
    if (visual_on) {
      topics.push_back(image_a);
      topics.push_back(image_b);
    }
  }
  if (o.lidar) topics.push_back(o.lidar_topic);
  int lidar_state = 0;  // 0: not set up yet, 1: on, -1: refused / no extrinsic
  std::deque<sensor_msgs::Image::ConstPtr> pending_a, pending_b;  // unpaired images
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
    } else if (o.lidar && mi.getTopic() == o.lidar_topic) {
      const auto msg = mi.instantiate<sensor_msgs::PointCloud2>();
      if (!msg || lidar_state < 0) continue;
      if (lidar_state == 0) {
        core::Pose3 T_base_lidar;
        if (!extrinsic(extrinsics, msg->header.frame_id, o.base_frame, &T_base_lidar)) {
          ++stats.dropped["lidar_unknown_frame"];
          continue;
        }
        lidar_state = !sinks.lidar_setup || sinks.lidar_setup(T_base_lidar) ? 1 : -1;
        if (lidar_state < 0) continue;
      }
      core::lidar::LidarSweep sweep;
      const std::string err = conversions::sweepFromMsg(*msg, &sweep);
      if (!err.empty()) {
        ++stats.dropped["lidar_" + err.substr(0, err.find(':'))];
        continue;
      }
      ++stats.lidar_sweeps;
      if (sinks.lidar) sinks.lidar(sweep);
    } else if (visual_on && (mi.getTopic() == image_a || mi.getTopic() == image_b)) {
      const auto msg = mi.instantiate<sensor_msgs::Image>();
      if (!msg) continue;
      auto& mine = mi.getTopic() == image_a ? pending_a : pending_b;
      auto& other = mi.getTopic() == image_a ? pending_b : pending_a;
      // Exact-stamp pairing (as the nodelet's ExactTime policy); older partners are unpaired.
      while (!other.empty() && other.front()->header.stamp < msg->header.stamp) {
        other.pop_front();
        ++stats.dropped["visual_unpaired"];
      }
      if (other.empty() || other.front()->header.stamp != msg->header.stamp) {
        mine.push_back(msg);
        if (mine.size() > 10) {
          mine.pop_front();
          ++stats.dropped["visual_unpaired"];
        }
        continue;
      }
      const auto a = mi.getTopic() == image_a ? msg : other.front();
      const auto b = mi.getTopic() == image_a ? other.front() : msg;
      other.pop_front();
      std::string why;
      const auto ia = conversions::monoImage(a, &why);
      const auto ib = rgbd ? conversions::depthImage(b, &why) : conversions::monoImage(b, &why);
      if (!ia || !ib) {
        ++stats.dropped["visual_" + why.substr(0, why.find(':'))];
        continue;
      }
      ++stats.visual_frames;
      if (rgbd && sinks.rgbd) sinks.rgbd(conversions::toSec(a->header.stamp), ia->image, ib->image);
      if (!rgbd && sinks.stereo) {
        sinks.stereo(conversions::toSec(a->header.stamp), conversions::toSec(b->header.stamp),
                     ia->image, ib->image);
      }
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
