// Feeds each kind of bad sweep to the LiDAR front-end nodelet and waits for its diagnostics
// key; after each one a good simulated sweep must still give a measurement (state and map
// kept, nothing crashed). The nodelet with invalid parameters must report ERROR.
#include "dynamic_fusion_slam/core/pipeline/sim_lidar.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "dynamic_fusion_slam/ros/lidar_conversions.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/make_shared.hpp>

#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace dfs = dynamic_fusion_slam;
namespace core = dynamic_fusion_slam::core;

namespace {

struct Diag {
  void cb(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& s : msg->status) {
      for (const auto& kv : s.values) values[s.name + "|" + kv.key] = kv.value;
      levels[s.name] = s.level;
    }
  }
  bool has(const std::string& part, const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& kv : values) {
      const auto bar = kv.first.find('|');
      if (kv.first.substr(0, bar).find(part) != std::string::npos && kv.first.substr(bar + 1) == key)
        return true;
    }
    return false;
  }
  int level(const std::string& part) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& kv : levels)
      if (kv.first.find(part) != std::string::npos) return kv.second;
    return -1;
  }
  std::mutex mutex;
  std::map<std::string, std::string> values;
  std::map<std::string, int> levels;
};

struct Count {
  void cb(const dynamic_fusion_slam::SensorMeasurement::ConstPtr&) { ++n; }
  int n = 0;
};

class Sweeps : public core::sim::SimSink {
 public:
  void onLidar(const core::sim::LidarScan& s) override { scans.push_back(s); }
  std::vector<core::sim::LidarScan> scans;
};

bool waitFor(const std::function<bool()>& cond, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (cond()) return true;
    ros::WallDuration(0.02).sleep();
  }
  return cond();
}

class LidarBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    core::sim::ScenarioOptions so = core::sim::loadScenario(
        std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml");
    so.duration = 2.5;
    so.camera.enabled = false;
    so.wheel.enabled = false;
    so.imu.enabled = false;
    so.faults.clear();
    core::sim::Simulator sim(so);
    sim.run(sweeps_);
    T_base_lidar_ = sim.rig().T_base_lidar;
    tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    tf2_msgs::TFMessage tf;
    geometry_msgs::TransformStamped t;
    t.header.frame_id = "base_link";
    t.child_frame_id = "lidar_link";
    t.transform.translation.z = T_base_lidar_.translation().z();
    t.transform.rotation.w = 1.0;
    tf.transforms.push_back(t);
    tf_pub_.publish(tf);
    cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("/points_raw", 10);
    meas_sub_ = nh_.subscribe("/measurements", 50, &Count::cb, &count_);
    diag_sub_ = nh_.subscribe("/diagnostics", 50, &Diag::cb, &diag_);
    ASSERT_TRUE(waitFor([this] { return cloud_pub_.getNumSubscribers() > 0; }, 20.0))
        << "the nodelet never subscribed to points_raw";
  }

  sensor_msgs::PointCloud2 good(std::size_t k) {
    return dfs::conversions::sweepToMsg(core::sweepFromSim(sweeps_.scans.at(k), 1000.0), "lidar_link");
  }
  void publish(const sensor_msgs::PointCloud2& m) {
    cloud_pub_.publish(boost::make_shared<sensor_msgs::PointCloud2>(m));
  }
  /// A good sweep gives a measurement (the state survived the bad one).
  void expectMeasurement(const std::string& after) {
    const int before = count_.n;
    publish(good(next_++));
    EXPECT_TRUE(waitFor([&] { return count_.n > before; }, 10.0))
        << "no measurement from a good sweep after " << after;
  }
  void expectKey(const std::string& key) {
    EXPECT_TRUE(waitFor([&] { return diag_.has("lidar front-end", "drop_" + key); }, 10.0))
        << "diagnostics key missing: drop_" << key;
  }

  ros::NodeHandle nh_;
  Sweeps sweeps_;
  core::Pose3 T_base_lidar_;
  ros::Publisher tf_pub_, cloud_pub_;
  ros::Subscriber meas_sub_, diag_sub_;
  Count count_;
  Diag diag_;
  std::size_t next_ = 0;
};

TEST_F(LidarBadInput, EachKindIsDroppedWithItsKeyAndTheStateIsKept) {
  ASSERT_GE(sweeps_.scans.size(), 22u);
  publish(good(next_++));  // initialises the map
  ros::WallDuration(0.3).sleep();
  expectMeasurement("the first sweep");

  sensor_msgs::PointCloud2 empty = good(next_);
  empty.width = 0;
  empty.row_step = 0;
  empty.data.clear();
  empty.header.stamp += ros::Duration(0.05);
  publish(empty);
  expectKey("empty");
  expectMeasurement("an empty cloud");

  core::lidar::LidarSweep nan = core::sweepFromSim(sweeps_.scans.at(next_), 1000.0);
  nan.stamp -= 0.05;
  for (auto& p : nan.points) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  publish(dfs::conversions::sweepToMsg(nan, "lidar_link"));
  expectKey("all_nan");
  expectMeasurement("an all-NaN cloud");

  sensor_msgs::PointCloud2 noz = good(next_);
  noz.header.stamp -= ros::Duration(0.05);
  noz.fields.erase(noz.fields.begin() + 2);  // z
  publish(noz);
  expectKey("missing_fields");
  expectMeasurement("a cloud without z");

  sensor_msgs::PointCloud2 ints = good(next_);
  ints.header.stamp -= ros::Duration(0.05);
  ints.fields[0].datatype = sensor_msgs::PointField::INT32;
  publish(ints);
  expectKey("field_type");
  expectMeasurement("integer coordinates");

  publish(good(next_ - 1));  // the last good sweep again
  expectKey("timestamp_duplicate");
  publish(good(next_ - 3));  // an older one
  expectKey("timestamp_backwards");
  expectMeasurement("duplicate and older stamps");

  core::lidar::LidarSweep far = core::sweepFromSim(sweeps_.scans.at(next_), 1000.0);
  far.stamp -= 0.05;
  for (auto& p : far.points) {
    p.x *= 1e4f;
    p.y *= 1e4f;
    p.z *= 1e4f;
  }
  publish(dfs::conversions::sweepToMsg(far, "lidar_link"));
  expectKey("absurd_range");
  expectMeasurement("absurd ranges");

  sensor_msgs::PointCloud2 nowhere = good(next_);
  nowhere.header.stamp -= ros::Duration(0.05);
  nowhere.header.frame_id = "nowhere_link";
  publish(nowhere);
  expectKey("unknown_frame");
  expectMeasurement("an unknown frame");

  // Sweeps without ring and time: recovered from elevation / azimuth, still registered.
  core::lidar::LidarSweep bare = core::sweepFromSim(sweeps_.scans.at(next_++), 1000.0);
  bare.has_ring = bare.has_time = false;
  const int before = count_.n;
  publish(dfs::conversions::sweepToMsg(bare, "lidar_link"));
  EXPECT_TRUE(waitFor([&] { return count_.n > before; }, 10.0))
      << "a cloud without ring and time fields must go through the fallback path";

  EXPECT_EQ(diag_.level("badparam"), diagnostic_msgs::DiagnosticStatus::ERROR)
      << "invalid parameters must be reported as ERROR";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "lidar_bad_input_tester");
  return RUN_ALL_TESTS();
}
