/**
 * @file simulate.cpp
 * @brief Writes a simulated scenario to a rosbag (no roscore needed) plus a TUM ground truth.
 *
 * simulate --scenario scenarios/indoor_hall.yaml --out /tmp/x.bag [--duration S] [--seed N]
 *          [--no-stereo] [--no-lidar] [--no-imu] [--no-wheel] [--rgbd] [--epoch S]
 *          [--no-compression]
 * Topics: /imu/data, /points_raw, /stereo/{left,right}/{image_raw,camera_info} or
 * /rgbd/{image,depth,camera_info}, /odom_in, /ground_truth, /tf_static.
 * Writes <out>.gt.tum (t tx ty tz qx qy qz qw of base_link in map, t = epoch + sim time).
 */
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "dynamic_fusion_slam/ros/sim_conversions.h"

#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/make_shared.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <string>

namespace sim = dynamic_fusion_slam::core::sim;
namespace sc = dynamic_fusion_slam::sim_conversions;

namespace {

struct Args {
  std::string scenario, out;
  double duration = -1.0, epoch = 1000.0;
  long long seed = -1;
  bool stereo = true, lidar = true, imu = true, wheel = true, rgbd = false, compress = true;
};

void usage() {
  std::cerr << "usage: simulate --scenario FILE.yaml --out OUT.bag [--duration S] [--seed N] [--no-stereo]\n"
               "                [--no-lidar] [--no-imu] [--no-wheel] [--rgbd] [--epoch S] [--no-compression]\n";
}

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (k == "--scenario") { const char* v = value(); if (!v) return false; a.scenario = v; }
    else if (k == "--out") { const char* v = value(); if (!v) return false; a.out = v; }
    else if (k == "--duration") { const char* v = value(); if (!v) return false; a.duration = std::atof(v); }
    else if (k == "--seed") { const char* v = value(); if (!v) return false; a.seed = std::atoll(v); }
    else if (k == "--epoch") { const char* v = value(); if (!v) return false; a.epoch = std::atof(v); }
    else if (k == "--no-stereo") a.stereo = false;
    else if (k == "--no-lidar") a.lidar = false;
    else if (k == "--no-imu") a.imu = false;
    else if (k == "--no-wheel") a.wheel = false;
    else if (k == "--rgbd") a.rgbd = true;
    else if (k == "--no-compression") a.compress = false;
    else if (k == "-h" || k == "--help") return false;
    else { std::cerr << "unknown argument " << k << "\n"; return false; }
  }
  return !a.scenario.empty() && !a.out.empty();
}

/// Writes every simulated message into the bag (bag time = availability time).
class BagSink : public sim::SimSink {
 public:
  BagSink(rosbag::Bag& bag, const sim::Simulator& s, double epoch, std::ofstream& tum)
      : bag_(bag), sim_(s), epoch_(epoch), tum_(tum) {
    const sim::ImuOptions& o = s.scenario().imu;
    gyro_sigma_ = o.gyro_noise_density * std::sqrt(o.rate);
    accel_sigma_ = o.accel_noise_density * std::sqrt(o.rate);
  }
  void onImu(const dynamic_fusion_slam::core::ImuSample& m) override {
    write("/imu/data", m.t, sc::toImuMsg(m, epoch_, frames_.imu, gyro_sigma_, accel_sigma_));
  }
  void onLidar(const sim::LidarScan& s) override {
    write("/points_raw", s.stamp + s.sweep_duration, sc::toPointCloud2(s, epoch_, frames_.lidar));
  }
  void onStereo(const sim::StereoFrame& f) override {
    const ros::Time st = sc::toStamp(f.stamp, epoch_);
    const auto& K = sim_.rig().camera;
    write("/stereo/left/image_raw", f.stamp, sc::toImageMsg(f.left, st, frames_.camera_left));
    write("/stereo/right/image_raw", f.stamp, sc::toImageMsg(f.right, st, frames_.camera_right));
    write("/stereo/left/camera_info", f.stamp, sc::toCameraInfo(K, st, frames_.camera_left, false));
    write("/stereo/right/camera_info", f.stamp, sc::toCameraInfo(K, st, frames_.camera_right, true));
  }
  void onRgbd(const sim::RgbdFrame& f) override {
    const ros::Time st = sc::toStamp(f.stamp, epoch_);
    write("/rgbd/image", f.stamp, sc::toImageMsg(f.image, st, frames_.camera_left));
    write("/rgbd/depth", f.stamp, sc::toImageMsg(f.depth, st, frames_.camera_left));
    write("/rgbd/camera_info", f.stamp, sc::toCameraInfo(sim_.rig().camera, st, frames_.camera_left, false));
  }
  void onWheelOdom(const sim::WheelOdom& w) override { write("/odom_in", w.stamp, sc::toOdometryMsg(w, epoch_, frames_)); }
  void onGroundTruth(const dynamic_fusion_slam::core::NavState& n) override {
    write("/ground_truth", n.t, sc::toGroundTruthMsg(n, epoch_, frames_));
    const Eigen::Quaterniond q(n.pose.linear());
    const auto& p = n.pose.translation();
    tum_ << std::fixed << std::setprecision(6) << epoch_ + n.t << ' ' << std::setprecision(9) << p.x() << ' ' << p.y()
         << ' ' << p.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
  }
  /// /tf_static once, on a latched connection (as `rosbag record` stores a latched topic):
  /// `rosbag play` then advertises it latched, so nodes that subscribe after the first
  /// message (nodelets still loading, rviz) still get the extrinsics.
  void writeStatic() {
    const tf2_msgs::TFMessage msg = sc::toStaticTf(sim_.rig(), sc::toStamp(0.0, epoch_), frames_);
    auto header = boost::make_shared<ros::M_string>();
    (*header)["type"] = ros::message_traits::datatype(msg);
    (*header)["md5sum"] = ros::message_traits::md5sum(msg);
    (*header)["message_definition"] = ros::message_traits::definition(msg);
    (*header)["callerid"] = "/simulate";
    (*header)["latching"] = "1";
    bag_.write("/tf_static", sc::toStamp(0.0, epoch_), msg, header);
    ++counts_["/tf_static"];
  }
  const std::map<std::string, std::size_t>& counts() const { return counts_; }

 private:
  template <typename M>
  void write(const std::string& topic, double t_sim, const M& msg) {
    bag_.write(topic, sc::toStamp(t_sim, epoch_), msg);
    ++counts_[topic];
  }

  rosbag::Bag& bag_;
  const sim::Simulator& sim_;
  double epoch_;
  std::ofstream& tum_;
  sc::SimFrames frames_;
  double gyro_sigma_ = 0.0, accel_sigma_ = 0.0;
  std::map<std::string, std::size_t> counts_;
};

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!parse(argc, argv, a)) {
    usage();
    return 2;
  }
  if (!(a.epoch > 0.0) || !std::isfinite(a.epoch)) {
    std::cerr << "--epoch must be > 0\n";
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    sim::ScenarioOptions s = sim::loadScenario(a.scenario);
    if (a.duration > 0.0) s.duration = a.duration;
    if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
    s.imu.enabled = s.imu.enabled && a.imu;
    s.lidar.enabled = s.lidar.enabled && a.lidar;
    s.wheel.enabled = s.wheel.enabled && a.wheel;
    if (a.rgbd) s.camera.mode = sim::CameraMode::Rgbd;
    s.camera.enabled = s.camera.enabled && (a.stereo || a.rgbd);
    sim::Simulator simulator(s);
    rosbag::Bag bag;
    bag.open(a.out, rosbag::bagmode::Write);
    if (a.compress) bag.setCompression(rosbag::compression::LZ4);
    std::ofstream tum(a.out + ".gt.tum");
    if (!tum) throw std::runtime_error("cannot write " + a.out + ".gt.tum");
    tum << "# timestamp tx ty tz qx qy qz qw (base_link in map), scenario " << s.name << " seed " << s.seed << "\n";
    BagSink sink(bag, simulator, a.epoch, tum);
    sink.writeStatic();
    const sim::SimStats st = simulator.run(sink);
    bag.close();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("simulate: scenario %s (%s), seed %llu, %.1f s simulated in %.1f s wall\n", s.name.c_str(),
                simulator.world().description().c_str(), static_cast<unsigned long long>(s.seed), s.duration, wall);
    std::printf("  lidar casting %.1f s, camera rendering %.1f s (wall, inside the run)\n", st.lidar_seconds,
                st.camera_seconds);
    for (const auto& kv : sink.counts()) std::printf("  %-28s %8zu\n", kv.first.c_str(), kv.second);
    std::printf("  wrote %s and %s.gt.tum\n", a.out.c_str(), a.out.c_str());
  } catch (const std::exception& e) {
    std::cerr << "simulate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
