// Plays the simulated bag itself (with /clock, at a reduced rate) into the LiDAR front-end and
// the adaptive fusion nodelet, leaving out /points_raw in a window: the injected LiDAR dropout.
// Asserts that sensor_health and sensor_weights react to it (the LiDAR fails and loses its
// weight during the gap, and recovers after it) and that the fused odometry ends within a
// tolerance of the ground truth (the start aligned, as the estimator starts at the origin).
// Also: the fusion's /diagnostics carry the latency figures, total and split at the arrival,
// and raise the fusion's entry to WARN naming the LiDAR while it has failed.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_fusion_slam/SensorHealth.h>
#include <dynamic_fusion_slam/SensorWeights.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <topic_tools/shape_shifter.h>

#include <Eigen/Geometry>

#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace {

Eigen::Isometry3d toPose(const geometry_msgs::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  T.linear() = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z)
                   .normalized()
                   .toRotationMatrix();
  return T;
}

struct Listener {
  std::mutex m;
  // (bag-relative time, state / weight) of the LiDAR
  std::vector<std::pair<double, int>> lidar_state;
  std::vector<std::pair<double, double>> lidar_weight;
  std::vector<std::pair<double, Eigen::Isometry3d>> odom;
  std::map<std::string, std::string> fusion_diag;  // the latest entry with latency figures
  struct Summary {
    double t;
    int level;
    std::string message;
  };
  std::vector<Summary> fusion_summaries;  // every entry of the fusion's own status
  double t0 = 0.0;

  void diagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> l(m);
    for (const auto& st : msg->status) {
      std::map<std::string, std::string> kv;
      for (const auto& v : st.values) kv[v.key] = v.value;
      if (kv.count("latency_samples")) fusion_diag = kv;
      if (kv.count("estimator") && kv.count("mode")) {
        fusion_summaries.push_back({msg->header.stamp.toSec() - t0, st.level, st.message});
      }
    }
  }

  void health(const dynamic_fusion_slam::SensorHealth::ConstPtr& msg) {
    std::lock_guard<std::mutex> l(m);
    for (const auto& s : msg->sensors) {
      if (s.sensor_id == "lidar") lidar_state.push_back({msg->header.stamp.toSec() - t0, s.state});
    }
  }
  void weights(const dynamic_fusion_slam::SensorWeights::ConstPtr& msg) {
    std::lock_guard<std::mutex> l(m);
    for (const auto& s : msg->sensors) {
      if (s.sensor_id == "lidar") lidar_weight.push_back({msg->header.stamp.toSec() - t0, s.weight});
    }
  }
  void odometry(const nav_msgs::Odometry::ConstPtr& msg) {
    std::lock_guard<std::mutex> l(m);
    odom.push_back({msg->header.stamp.toSec() - t0, toPose(msg->pose.pose)});
  }
};

TEST(FusionSimDropout, HealthAndWeightsReactAndTheEstimateStaysClose) {
  ros::NodeHandle nh, pnh("~");
  std::string bag_file;
  ASSERT_TRUE(pnh.getParam("bag", bag_file));
  const double rate = pnh.param("rate", 0.5);
  const double gap_start = pnh.param("dropout_start", 2.5);
  const double gap_end = pnh.param("dropout_end", 4.0);
  const double tolerance = pnh.param("position_tolerance", 0.5);

  Listener l;
  ros::Subscriber hs = nh.subscribe("/sensor_health", 100, &Listener::health, &l);
  ros::Subscriber ws = nh.subscribe("/sensor_weights", 100, &Listener::weights, &l);
  ros::Subscriber os = nh.subscribe("/odometry", 2000, &Listener::odometry, &l);
  ros::Subscriber ds = nh.subscribe("/diagnostics", 100, &Listener::diagnostics, &l);
  ros::Publisher clock = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  rosbag::Bag bag;
  bag.open(bag_file, rosbag::bagmode::Read);
  const std::vector<std::string> topics = {"/imu/data", "/points_raw", "/odom_in", "/tf_static",
                                           "/ground_truth"};
  rosbag::View view(bag, rosbag::TopicQuery(topics));
  std::map<std::string, ros::Publisher> pubs;
  std::vector<std::pair<double, Eigen::Isometry3d>> gt;
  const double t0 = view.getBeginTime().toSec();
  l.t0 = t0;
  // Let the nodelets subscribe before anything is published.
  for (const rosbag::ConnectionInfo* c : view.getConnections()) {
    if (pubs.count(c->topic)) continue;
    ros::AdvertiseOptions opts(c->topic, 2000, c->md5sum, c->datatype, c->msg_def);
    opts.latch = c->topic == "/tf_static";
    pubs[c->topic] = nh.advertise(opts);
  }
  ros::WallDuration(3.0).sleep();
  const ros::WallTime wall0 = ros::WallTime::now();
  int dropped = 0;
  for (const rosbag::MessageInstance& mi : view) {
    const double t = mi.getTime().toSec() - t0;
    const ros::WallTime due = wall0 + ros::WallDuration(t / rate);
    if (due > ros::WallTime::now()) (due - ros::WallTime::now()).sleep();
    rosgraph_msgs::Clock c;
    c.clock = mi.getTime();
    clock.publish(c);
    if (mi.getTopic() == "/ground_truth") {
      auto g = mi.instantiate<nav_msgs::Odometry>();
      if (g) gt.push_back({t, toPose(g->pose.pose)});
      continue;
    }
    if (mi.getTopic() == "/points_raw" && t >= gap_start && t < gap_end) {
      ++dropped;
      continue;
    }
    auto ss = mi.instantiate<topic_tools::ShapeShifter>();
    if (ss) pubs[mi.getTopic()].publish(*ss);
  }
  bag.close();
  ros::WallDuration(2.0).sleep();
  spinner.stop();

  std::lock_guard<std::mutex> lock(l.m);
  EXPECT_GT(dropped, 10);
  ASSERT_FALSE(l.lidar_state.empty()) << "no sensor_health with the lidar";
  ASSERT_FALSE(l.lidar_weight.empty()) << "no sensor_weights with the lidar";
  ASSERT_GT(l.odom.size(), 100u);
  ASSERT_FALSE(gt.empty());

  bool failed_in_gap = false, healthy_before = false, back_after = false;
  for (const auto& s : l.lidar_state) {
    if (s.first < gap_start && s.second == dynamic_fusion_slam::SensorHealthStatus::HEALTHY) healthy_before = true;
    if (s.first > gap_start + 0.6 && s.first < gap_end + 0.05 &&
        s.second == dynamic_fusion_slam::SensorHealthStatus::FAILED) {
      failed_in_gap = true;
    }
    if (s.first > gap_end + 0.3 && (s.second == dynamic_fusion_slam::SensorHealthStatus::HEALTHY ||
                                    s.second == dynamic_fusion_slam::SensorHealthStatus::RECOVERING)) {
      back_after = true;
    }
  }
  EXPECT_TRUE(healthy_before);
  EXPECT_TRUE(failed_in_gap) << "the lidar never reported FAILED during the dropout";
  EXPECT_TRUE(back_after) << "the lidar did not come back after the dropout";
  double min_gap_weight = 1.0, last_weight = 0.0;
  for (const auto& w : l.lidar_weight) {
    if (w.first > gap_start + 0.6 && w.first < gap_end) min_gap_weight = std::min(min_gap_weight, w.second);
    last_weight = w.second;
  }
  EXPECT_LT(min_gap_weight, 0.5) << "the lidar kept its weight through the dropout";
  EXPECT_GT(last_weight, 0.5) << "the lidar did not get its weight back";

  // Latency figures: every LiDAR measurement the fusion processed is counted in total and, split
  // at its arrival, in the front-end and fusion parts; each part is non-negative and no part's
  // median exceeds the total's maximum.
  ASSERT_TRUE(l.fusion_diag.count("latency_samples")) << "no latency figures on /diagnostics";
  const auto num = [&l](const std::string& k) {
    return l.fusion_diag.count(k) ? std::stod(l.fusion_diag.at(k)) : -1.0;
  };
  EXPECT_GT(num("lidar_latency_samples"), 20.0);  // 6 s at 10 Hz, 1.5 s left out
  EXPECT_GT(num("latency_fusion_samples"), 20.0);
  EXPECT_EQ(num("latency_fusion_samples"), num("latency_frontend_samples"));
  EXPECT_LE(num("latency_fusion_samples"), num("latency_samples"));
  for (const char* part : {"latency_frontend_", "latency_fusion_"}) {
    EXPECT_GE(num(std::string(part) + "median_ms"), 0.0) << part;
    EXPECT_LE(num(std::string(part) + "median_ms"), num("latency_max_ms")) << part;
  }

  // The fusion's /diagnostics entry: WARN with "lidar failed" while the LiDAR has failed, and
  // no such alert once it is back.
  bool warned_in_gap = false, clear_after = false;
  for (const auto& d : l.fusion_summaries) {
    const bool alert = d.message.find("lidar failed") != std::string::npos;
    if (alert && d.level == diagnostic_msgs::DiagnosticStatus::WARN && d.t > gap_start &&
        d.t < gap_end + 1.0) {
      warned_in_gap = true;
    }
    if (!alert && d.t > gap_end + 1.0) clear_after = true;
  }
  EXPECT_TRUE(warned_in_gap) << "no WARN naming the failed lidar on /diagnostics ("
                             << l.fusion_summaries.size() << " fusion entries)";
  EXPECT_TRUE(clear_after) << "the lidar alert stayed on /diagnostics after the dropout";

  // Align the start: the estimate's first pose to the truth at the same time.
  const auto gtAt = [&gt](double t) {
    const std::pair<double, Eigen::Isometry3d>* best = &gt.front();
    for (const auto& g : gt)
      if (std::abs(g.first - t) < std::abs(best->first - t)) best = &g;
    return best->second;
  };
  const Eigen::Isometry3d A = gtAt(l.odom.front().first) * l.odom.front().second.inverse();
  double next = 0.0;  // the error once per second of bag time, for the log
  for (const auto& o : l.odom) {
    if (o.first < next) continue;
    next = o.first + 1.0;
    int state = -1;
    for (const auto& s : l.lidar_state)
      if (s.first <= o.first) state = s.second;
    std::printf("t %.2f error %.3f m lidar state %d\n", o.first,
                ((A * o.second).translation() - gtAt(o.first).translation()).norm(), state);
  }
  const Eigen::Isometry3d end_est = A * l.odom.back().second;
  const Eigen::Isometry3d end_gt = gtAt(l.odom.back().first);
  const double err = (end_est.translation() - end_gt.translation()).norm();
  std::printf("final position error %.3f m after %.1f s (%d sweeps left out)\n", err,
              l.odom.back().first, dropped);
  EXPECT_LT(err, tolerance);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fusion_sim_dropout_tester");
  return RUN_ALL_TESTS();
}
