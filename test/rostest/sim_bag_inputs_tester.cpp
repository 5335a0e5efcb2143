// Reads the input monitor's /diagnostics while a simulated bag plays: each expected topic
// must arrive with the right type (typed subscription), frame and rate; the bag's static
// extrinsics and ground truth must reach the graph too, and the bag must store /tf_static on
// a latched connection (so that `rosbag play` latches it for nodes that subscribe late).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>
#include <sys/stat.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <map>
#include <mutex>
#include <set>

namespace {

struct Listener {
  void diag(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& s : msg->status) {
      auto& m = status[s.name];
      for (const auto& kv : s.values) m[kv.key] = kv.value;
      m["__level"] = std::to_string(static_cast<int>(s.level));
    }
  }
  void tf(const tf2_msgs::TFMessage::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& t : msg->transforms) static_children.insert(t.child_frame_id);
  }
  void gt(const nav_msgs::Odometry::ConstPtr&) { ++ground_truth; }
  std::mutex mutex;
  std::map<std::string, std::map<std::string, std::string>> status;
  std::set<std::string> static_children;
  int ground_truth = 0;
};

TEST(SimBagInputs, EveryTopicArrivesWithTypeFrameAndRate) {
  ros::NodeHandle nh, pnh("~");
  std::string bag;
  pnh.getParam("bag", bag);
  struct stat st;
  ASSERT_EQ(::stat(bag.c_str(), &st), 0) << "test bag missing: " << bag;
  XmlRpc::XmlRpcValue expected;
  ASSERT_TRUE(pnh.getParam("expected", expected));
  double tol = 0.1, min_seconds = 3.0;
  pnh.getParam("rate_tolerance", tol);
  pnh.getParam("min_messages_seconds", min_seconds);

  Listener l;
  ros::Subscriber ds = nh.subscribe("/diagnostics", 100, &Listener::diag, &l);
  ros::Subscriber ts = nh.subscribe("/tf_static", 10, &Listener::tf, &l);
  ros::Subscriber gs = nh.subscribe("/ground_truth", 100, &Listener::gt, &l);

  const auto ready = [&]() {
    std::lock_guard<std::mutex> lock(l.mutex);
    for (int i = 0; i < expected.size(); ++i) {
      const std::string topic = static_cast<std::string>(expected[i][0]);
      const double rate = static_cast<double>(expected[i][1]);
      auto it = l.status.find("input_monitor: input " + topic);
      if (it == l.status.end()) return false;
      if (std::stod(it->second["count"]) < rate * min_seconds) return false;
    }
    return true;
  };
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(60.0);
  while (ros::ok() && ros::WallTime::now() < deadline && !ready()) {
    ros::spinOnce();
    ros::WallDuration(0.1).sleep();
  }
  ros::spinOnce();
  std::lock_guard<std::mutex> lock(l.mutex);
  for (int i = 0; i < expected.size(); ++i) {
    const std::string topic = static_cast<std::string>(expected[i][0]);
    const double rate = static_cast<double>(expected[i][1]);
    auto it = l.status.find("input_monitor: input " + topic);
    ASSERT_NE(it, l.status.end()) << "no diagnostics for " << topic;
    auto& v = it->second;
    std::printf("%-28s type %-24s frame %-22s count %6s rate %8s\n", topic.c_str(), v["type"].c_str(),
                v["frame"].c_str(), v["count"].c_str(), v["rate"].c_str());
    EXPECT_EQ(v["__level"], "0") << topic << " not OK";
    EXPECT_EQ(v["bad_frame"], "0") << topic << ": frame " << v["frame"] << " != " << v["expected_frame"];
    EXPECT_EQ(v["timestamp_not_increasing"], "0") << topic;
    EXPECT_EQ(v["bad_content"], "0") << topic;
    EXPECT_NEAR(std::stod(v["rate"]), rate, tol * rate) << topic;
  }
  for (const char* f : {"imu_link", "lidar_link", "camera_left_optical", "camera_right_optical"}) {
    EXPECT_TRUE(l.static_children.count(f)) << "no static transform to " << f;
  }
  EXPECT_GT(l.ground_truth, 10);
}

TEST(SimBagInputs, StaticTransformsAreLatchedInTheBag) {
  ros::NodeHandle pnh("~");
  std::string file;
  pnh.getParam("bag", file);
  rosbag::Bag bag;
  bag.open(file, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf_static"}));
  ASSERT_EQ(view.size(), 1u);
  ASSERT_EQ(view.getConnections().size(), 1u);
  const rosbag::ConnectionInfo* c = view.getConnections()[0];
  ASSERT_TRUE(c->header);
  const auto it = c->header->find("latching");
  ASSERT_NE(it, c->header->end()) << "/tf_static connection without a latching field";
  EXPECT_EQ(it->second, "1");
  EXPECT_EQ(c->datatype, "tf2_msgs/TFMessage");
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_bag_inputs_tester");
  return RUN_ALL_TESTS();
}
