// Checks the fusion nodelet on a real bag against the same core run offline in this process,
// and both against an external reference position.
#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"
#include "dynamic_fusion_slam/core/pipeline/pipeline.h"
#include "dynamic_fusion_slam/ros/bag_input.h"

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sys/stat.h>

#include <mutex>

namespace {

class Listener {
 public:
  void cb(const nav_msgs::Odometry::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_ = msg;
  }
  nav_msgs::Odometry::ConstPtr last() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }

 private:
  std::mutex mutex_;
  nav_msgs::Odometry::ConstPtr last_;
};

bool fileExists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

TEST(FusionRealBag, NodeletMatchesOfflineCoreAndReference) {
  ros::NodeHandle nh, pnh("~");
  std::string bag, odom_topic;
  double end_stamp = 0.0, nodelet_tol = 0.05, ref_tol = 1.5;
  std::vector<double> reference;
  pnh.getParam("bag", bag);
  pnh.getParam("odom_topic", odom_topic);
  pnh.getParam("end_stamp", end_stamp);
  pnh.getParam("nodelet_tolerance", nodelet_tol);
  pnh.getParam("reference", reference);
  pnh.getParam("reference_tolerance", ref_tol);
  if (!fileExists(bag)) GTEST_SKIP() << "real data not found at " << bag << "; skipping";
  ASSERT_EQ(reference.size(), 3u);

  Listener listener;
  ros::Subscriber sub = nh.subscribe("odometry", 100, &Listener::cb, &listener);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(100.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    const auto last = listener.last();
    if (last && last->header.stamp.toSec() >= end_stamp) break;
    ros::WallDuration(0.05).sleep();
  }
  const auto last = listener.last();
  ASSERT_TRUE(last) << "no odometry from the fusion nodelet";
  ASSERT_GE(last->header.stamp.toSec(), end_stamp) << "the bag did not play to its end in time";

  // The same core, offline, on the same bag.
  using namespace dynamic_fusion_slam;
  core::EstimatorOptions eo;
  core::Pipeline pipeline(core::makeEstimator(eo));
  BagInputOptions bo;
  bo.odom_topic = odom_topic;
  BagInputSinks sinks;
  sinks.imu = [&pipeline](const core::ImuSample& s) { pipeline.addImu(s); };
  sinks.measurement = [&pipeline](const core::SensorMeasurement& m) { pipeline.addMeasurement(m); };
  playBag(bag, bo, sinks);
  ASSERT_FALSE(pipeline.trajectory().empty());
  const Eigen::Vector3d offline = pipeline.trajectory().back().pose.translation();
  const Eigen::Vector3d online(last->pose.pose.position.x, last->pose.pose.position.y,
                               last->pose.pose.position.z);
  const Eigen::Vector3d ref(reference[0], reference[1], reference[2]);
  std::printf("nodelet final (%.4f %.4f %.4f)  offline final (%.4f %.4f %.4f)  reference (%.4f %.4f %.4f)\n",
              online.x(), online.y(), online.z(), offline.x(), offline.y(), offline.z(), ref.x(),
              ref.y(), ref.z());
  EXPECT_LT((online - offline).norm(), nodelet_tol);
  EXPECT_LT((offline - ref).norm(), ref_tol);
  EXPECT_LT((online - ref).norm(), ref_tol);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fusion_real_bag_tester");
  return RUN_ALL_TESTS();
}
