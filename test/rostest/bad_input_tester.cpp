// Feeds each kind of bad input to the nodelets and waits for its diagnostics key.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>

#include <boost/make_shared.hpp>

#include <cmath>
#include <map>
#include <mutex>
#include <set>

namespace {

class DiagnosticsListener {
 public:
  void cb(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status) {
      for (const auto& kv : s.values) values_[s.name + "|" + kv.key] = kv.value;
      levels_[s.name] = s.level;
    }
  }
  /// Value of @p key in the first status whose name contains @p status_part ("" if none).
  std::string value(const std::string& status_part, const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& kv : values_) {
      const auto bar = kv.first.find('|');
      if (kv.first.substr(0, bar).find(status_part) != std::string::npos &&
          kv.first.substr(bar + 1) == key) {
        return kv.second;
      }
    }
    return "";
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::string> values_;
  std::map<std::string, int> levels_;
};

class OdomListener {
 public:
  void cb(const nav_msgs::Odometry::ConstPtr& msg) {
    ++count;
    const auto& p = msg->pose.pose.position;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) ++non_finite;
  }
  int count = 0;
  int non_finite = 0;
};

sensor_msgs::ImuPtr imu(double t, const std::string& frame = "base_link") {
  auto m = boost::make_shared<sensor_msgs::Imu>();
  m->header.stamp = ros::Time(t);
  m->header.frame_id = frame;
  m->linear_acceleration.z = 9.80665;
  m->orientation_covariance[0] = -1.0;
  return m;
}

bool waitFor(const std::function<bool()>& pred, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (pred()) return true;
    ros::WallDuration(0.05).sleep();
  }
  return false;
}

TEST(BadInput, EachKindIsDroppedAndReported) {
  ros::NodeHandle nh;
  DiagnosticsListener diag;
  OdomListener odom;
  ros::Subscriber ds = nh.subscribe("/diagnostics", 100, &DiagnosticsListener::cb, &diag);
  ros::Subscriber os = nh.subscribe("odometry", 1000, &OdomListener::cb, &odom);
  ros::Publisher imu_pub = nh.advertise<sensor_msgs::Imu>("imu/data", 1000);
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("odom_in", 100);
  ros::Publisher meas_pub = nh.advertise<dynamic_fusion_slam::SensorMeasurement>("measurements", 100);
  ASSERT_TRUE(waitFor([&] { // Both nodelets live in one manager: one subscriber link per topic.
    return imu_pub.getNumSubscribers() >= 1 && odom_pub.getNumSubscribers() >= 1 &&
                                   meas_pub.getNumSubscribers() >= 1; }, 20.0));

  // The link counts as soon as the first nodelet of the manager subscribes; the fusion nodelet
  // may register its callback a moment later. Keep sending good IMU until it answers.
  double t = 100.0;
  bool answered = false;
  for (int round = 0; round < 10 && !answered; ++round) {
    for (int i = 0; i < 40; ++i, t += 0.005) {
      imu_pub.publish(imu(t));
      ros::WallDuration(0.002).sleep();
    }
    answered = waitFor([&] { return odom.count > 5; }, 1.0);
  }
  ASSERT_TRUE(answered) << "no odometry after good IMU";

  auto nan = imu(t);
  nan->angular_velocity.x = std::nan("");
  imu_pub.publish(nan);                  // NaN
  imu_pub.publish(imu(t - 1.0));         // out of order
  imu_pub.publish(imu(t + 0.01, "nowhere"));  // unknown frame
  auto o1 = boost::make_shared<nav_msgs::Odometry>();
  o1->header.stamp = ros::Time(t);
  o1->pose.pose.orientation.w = 1.0;
  odom_pub.publish(o1);
  auto o2 = boost::make_shared<nav_msgs::Odometry>(*o1);  // duplicate stamp
  odom_pub.publish(o2);
  auto m = boost::make_shared<dynamic_fusion_slam::SensorMeasurement>();
  m->sensor_id = "lidar";
  m->kind = dynamic_fusion_slam::SensorMeasurement::KIND_LIDAR;
  m->valid = true;
  m->t_start = ros::Time(t - 0.1);
  m->t_end = ros::Time(t);
  m->header.stamp = m->t_end;
  m->pose.pose.orientation.w = 1.0;  // covariance left all zero: not positive definite
  meas_pub.publish(m);
  for (int i = 0; i < 10; ++i, t += 0.005) imu_pub.publish(imu(t + 0.02));  // good again

  EXPECT_TRUE(waitFor([&] { return !diag.value("fusion", "imu_input").empty(); }, 15.0));
  EXPECT_TRUE(waitFor([&] { return !diag.value("fusion", "imu_frame").empty(); }, 5.0));
  EXPECT_TRUE(waitFor([&] { return !diag.value("fusion", "wheel_odom_timestamp").empty(); }, 5.0));
  EXPECT_TRUE(waitFor([&] { return !diag.value("fusion", "lidar_input").empty(); }, 5.0));
  EXPECT_TRUE(waitFor([&] {
    const std::string v = diag.value("input /imu/data", "timestamp_not_increasing");
    return !v.empty() && std::stoi(v) >= 1;
  }, 5.0));
  EXPECT_TRUE(waitFor([&] {
    const std::string v = diag.value("input /imu/data", "bad_content");
    return !v.empty() && std::stoi(v) >= 1;
  }, 5.0));
  const std::string lidar_rejected = diag.value("fusion", "lidar_rejected");
  EXPECT_EQ(lidar_rejected, "1");
  EXPECT_EQ(odom.non_finite, 0);
  std::printf("fusion imu_input: %s\nfusion lidar_input: %s\n", diag.value("fusion", "imu_input").c_str(),
              diag.value("fusion", "lidar_input").c_str());
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bad_input_tester");
  return RUN_ALL_TESTS();
}
