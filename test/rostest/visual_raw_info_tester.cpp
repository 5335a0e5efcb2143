// The visual front-end's raw camera_info + TF rig path: the simulated bag's camera_info (a
// rectified pair whose right P carries the baseline) is replaced, while the bag plays, by what
// an uncalibrated raw driver publishes: R all zero, P = [K | 0] for both cameras. The
// nodelet must then take the stereo extrinsic (and so the baseline) from /tf_static
// (camera_left -> camera_right). Checked: valid measurements arrive, and their translations
// have the scale of the ground truth over the same intervals (a wrong or missing baseline
// would scale them or give none).
#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <mutex>
#include <vector>

namespace {

/// Raw-driver form of a camera_info: no rectification, no baseline.
sensor_msgs::CameraInfo::Ptr rawInfo(const sensor_msgs::CameraInfo& in) {
  auto out = boost::make_shared<sensor_msgs::CameraInfo>(in);
  out->R.fill(0.0);
  out->P = {in.K[0], in.K[1], in.K[2], 0.0, in.K[3], in.K[4], in.K[5], 0.0, in.K[6], in.K[7], in.K[8], 0.0};
  return out;
}

struct Node {
  explicit Node(ros::NodeHandle& nh) {
    left_pub = nh.advertise<sensor_msgs::CameraInfo>("/stereo/left/camera_info", 5);
    right_pub = nh.advertise<sensor_msgs::CameraInfo>("/stereo/right/camera_info", 5);
  }
  void leftInfo(const sensor_msgs::CameraInfo::ConstPtr& m) {
    left_pub.publish(rawInfo(*m));
    std::lock_guard<std::mutex> lock(mutex);
    ++infos;
  }
  void rightInfo(const sensor_msgs::CameraInfo::ConstPtr& m) {
    right_had_baseline = right_had_baseline || m->P[3] != 0.0;
    right_pub.publish(rawInfo(*m));
  }
  void meas(const dynamic_fusion_slam::SensorMeasurement::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    msgs.push_back(m);
  }
  void truth(const nav_msgs::Odometry::ConstPtr& m) {
    const auto& p = m->pose.pose.position;
    std::lock_guard<std::mutex> lock(mutex);
    gt[m->header.stamp.toSec()] = Eigen::Vector3d(p.x, p.y, p.z);
  }
  /// Ground-truth position at t (linear between the neighbouring samples); false outside.
  bool position(double t, Eigen::Vector3d* p) const {
    auto hi = gt.lower_bound(t);
    if (hi == gt.end() || hi == gt.begin()) return false;
    auto lo = std::prev(hi);
    const double w = (t - lo->first) / std::max(1e-9, hi->first - lo->first);
    *p = (1.0 - w) * lo->second + w * hi->second;
    return true;
  }
  ros::Publisher left_pub, right_pub;
  std::mutex mutex;
  int infos = 0;
  bool right_had_baseline = false;
  std::vector<dynamic_fusion_slam::SensorMeasurement::ConstPtr> msgs;
  std::map<double, Eigen::Vector3d> gt;
};

TEST(VisualRawInfo, RigFromTfGivesMeasurementsWithTheTrueScale) {
  ros::NodeHandle nh, pnh("~");
  double bag_seconds = 6.0;
  pnh.getParam("bag_seconds", bag_seconds);
  Node node(nh);
  ros::Subscriber li = nh.subscribe("/bag/stereo/left/camera_info", 5, &Node::leftInfo, &node);
  ros::Subscriber ri = nh.subscribe("/bag/stereo/right/camera_info", 5, &Node::rightInfo, &node);
  ros::Subscriber ms = nh.subscribe("/measurements", 500, &Node::meas, &node);
  ros::Subscriber gs = nh.subscribe("/ground_truth", 2000, &Node::truth, &node);

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(100.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::WallDuration(0.02).sleep();  // callbacks run on the AsyncSpinner
    std::lock_guard<std::mutex> lock(node.mutex);
    if (node.msgs.size() > 2 &&
        node.msgs.back()->header.stamp.toSec() - node.msgs.front()->header.stamp.toSec() > bag_seconds - 1.0)
      break;
  }
  ros::WallDuration(0.5).sleep();

  std::lock_guard<std::mutex> lock(node.mutex);
  EXPECT_TRUE(node.right_had_baseline) << "the bag's right camera_info should carry the baseline";
  ASSERT_GT(node.infos, 0) << "no camera_info relayed";
  ASSERT_FALSE(node.msgs.empty()) << "no measurements: the rig from TF was not built";
  int valid = 0, compared = 0;
  double est = 0.0, truth = 0.0;
  for (const auto& m : node.msgs) {
    if (!m->valid) continue;
    ++valid;
    Eigen::Vector3d a, b;
    if (!node.position(m->t_start.toSec(), &a) || !node.position(m->t_end.toSec(), &b)) continue;
    const auto& p = m->pose.pose.position;
    est += Eigen::Vector3d(p.x, p.y, p.z).norm();
    truth += (b - a).norm();
    ++compared;
  }
  const double ratio = truth > 0.0 ? est / truth : 0.0;
  std::printf("visual_raw_info: %zu measurements, %d valid, %d compared: estimated path %.3f m, true %.3f m "
              "(ratio %.3f)\n", node.msgs.size(), valid, compared, est, truth, ratio);
  EXPECT_GT(valid, static_cast<int>(0.6 * node.msgs.size()));
  ASSERT_GT(compared, 20);
  EXPECT_GT(truth, 1.0) << "the robot should have moved";
  EXPECT_NEAR(ratio, 1.0, 0.1) << "translation scale off: baseline from TF wrong?";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "visual_raw_info_tester");
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);  // relays camera_info while the test waits
  spinner.start();
  return RUN_ALL_TESTS();
}
