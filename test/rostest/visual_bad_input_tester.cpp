// Feeds each kind of bad input to the visual front-end nodelets and waits for its diagnostics
// key; after each one a good pair must still give a measurement (state kept, nothing crashed).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <ros/topic.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/make_shared.hpp>

#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <string>

namespace {

constexpr int kW = 160, kH = 120;

struct Diag {
  void cb(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& s : msg->status) {
      for (const auto& kv : s.values) values[s.name + "|" + kv.key] = kv.value;
      levels[s.name] = s.level;
      messages[s.name] = s.message;
    }
  }
  /// Value of key in the first status whose name contains part ("" if none).
  std::string value(const std::string& part, const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& kv : values) {
      const auto bar = kv.first.find('|');
      if (kv.first.substr(0, bar).find(part) != std::string::npos && kv.first.substr(bar + 1) == key)
        return kv.second;
    }
    return "";
  }
  int level(const std::string& part) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& kv : levels)
      if (kv.first.find(part) != std::string::npos) return kv.second;
    return -1;
  }
  std::mutex mutex;
  std::map<std::string, std::string> values, messages;
  std::map<std::string, int> levels;
};

struct Count {
  void cb(const dynamic_fusion_slam::SensorMeasurement::ConstPtr&) { ++n; }
  int n = 0;
};

/// A textured mono8 image (the same seed gives the same texture, shifted by dx pixels).
sensor_msgs::ImagePtr textured(double t, const std::string& frame, int dx, int w = kW, int h = kH,
                               const std::string& enc = "mono8", int value = -1) {
  auto m = boost::make_shared<sensor_msgs::Image>();
  m->header.stamp = ros::Time(t);
  m->header.frame_id = frame;
  m->width = w;
  m->height = h;
  m->encoding = enc;
  const int bpp = enc == "32FC1" ? 4 : 1;
  m->step = w * bpp;
  m->data.resize(static_cast<std::size_t>(m->step) * h);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> d(0, 255);
  std::vector<std::uint8_t> tex(static_cast<std::size_t>((w + 64) * h));
  for (auto& p : tex) p = static_cast<std::uint8_t>(d(rng));
  const int step = static_cast<int>(m->step);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < step; ++u) {
      const std::uint8_t px = tex[static_cast<std::size_t>(v * (w + 64) + (u / bpp + dx + 32) % (w + 64))];
      m->data[static_cast<std::size_t>(v * step + u)] = value >= 0 ? static_cast<std::uint8_t>(value) : px;
    }
  return m;
}

sensor_msgs::CameraInfoPtr info(const std::string& frame, bool right, bool zero = false) {
  auto c = boost::make_shared<sensor_msgs::CameraInfo>();
  c->header.frame_id = frame;
  c->width = kW;
  c->height = kH;
  c->distortion_model = "plumb_bob";
  c->D.assign(5, 0.0);
  if (!zero) {
    c->K = {100, 0, 79.5, 0, 100, 59.5, 0, 0, 1};
    c->R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    c->P = {100, 0, 79.5, right ? -100 * 0.12 : 0.0, 0, 100, 59.5, 0, 0, 0, 1, 0};
  }
  return c;
}

class VisualBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    diag_sub_ = nh_.subscribe("/diagnostics", 200, &Diag::cb, &diag_);
    tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    tf2_msgs::TFMessage tf;
    for (const char* f : {"cam_left", "cam_right"}) {
      geometry_msgs::TransformStamped t;
      t.header.frame_id = "base_link";
      t.child_frame_id = f;
      t.transform.translation.x = std::string(f) == "cam_right" ? 0.12 : 0.0;
      // optical frame: z forward = base x, x right = -base y, y down = -base z
      t.transform.rotation.x = -0.5;
      t.transform.rotation.y = 0.5;
      t.transform.rotation.z = -0.5;
      t.transform.rotation.w = 0.5;
      tf.transforms.push_back(t);
    }
    tf_pub_.publish(tf);
    for (const char* ns : {"exact", "approx"}) {
      auto& p = pubs_[ns];
      const std::string b = std::string("/") + ns + "/stereo/";
      p.left = nh_.advertise<sensor_msgs::Image>(b + "left/image_raw", 10);
      p.right = nh_.advertise<sensor_msgs::Image>(b + "right/image_raw", 10);
      p.left_info = nh_.advertise<sensor_msgs::CameraInfo>(b + "left/camera_info", 10, true);
      p.right_info = nh_.advertise<sensor_msgs::CameraInfo>(b + "right/camera_info", 10, true);
      meas_subs_[ns] = nh_.subscribe(std::string("/") + ns + "/measurements", 100, &Count::cb, &counts_[ns]);
    }
    ros::WallDuration(1.0).sleep();  // connections
  }

  struct Pubs {
    ros::Publisher left, right, left_info, right_info;
  };

  /// Publishes `send` every 0.1 s until the diagnostics key appears (or 10 s pass).
  /// (With @p contains: until the key's value contains that text.)
  bool until(const std::string& ns, const std::string& key, const std::function<void()>& send,
             const std::string& contains = "") {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10.0);
    while (ros::ok() && ros::WallTime::now() < end) {
      send();
      ros::WallDuration(0.1).sleep();
      ros::spinOnce();
      const std::string v = diag_.value(ns + "/visual:", key);
      if (!v.empty() && v.find(contains) != std::string::npos) return true;
    }
    return false;
  }
  void pair(const std::string& ns, double tl, double tr, int dx) {
    pubs_[ns].left.publish(textured(tl, "cam_left", dx));
    pubs_[ns].right.publish(textured(tr, "cam_right", dx + 6));  // 6 px disparity: 2 m
  }
  /// A good pair afterwards still gives a measurement.
  void expectAlive(const std::string& ns) {
    const int before = counts_[ns].n;
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(5.0);
    while (ros::ok() && counts_[ns].n == before && ros::WallTime::now() < end) {
      pair(ns, next(), last_t_, (++dx_) % 3);
      ros::WallDuration(0.1).sleep();
      ros::spinOnce();
    }
    EXPECT_GT(counts_[ns].n, before) << ns << ": no measurement after the bad input";
  }
  double next() { return last_t_ += 0.05; }

  ros::NodeHandle nh_;
  Diag diag_;
  ros::Subscriber diag_sub_;
  ros::Publisher tf_pub_;
  std::map<std::string, Pubs> pubs_;
  std::map<std::string, ros::Subscriber> meas_subs_;
  std::map<std::string, Count> counts_;
  double last_t_ = 100.0;
  int dx_ = 0;
};

TEST_F(VisualBadInput, EachKindIsDroppedWithItsKey) {
  Pubs& p = pubs_["exact"];
  // Images before any camera_info, then a zero camera_info.
  EXPECT_TRUE(until("exact", "drop_camera_info", [&] { pair("exact", next(), last_t_, 0); },
                    "no camera_info"));
  p.left_info.publish(info("cam_left", false, true));
  p.right_info.publish(info("cam_right", true, true));
  ros::WallDuration(0.3).sleep();
  EXPECT_TRUE(until("exact", "drop_camera_info", [&] { pair("exact", next(), last_t_, 0); },
                    "all-zero K"));
  p.left_info.publish(info("cam_left", false));
  p.right_info.publish(info("cam_right", true));
  ros::WallDuration(0.3).sleep();
  expectAlive("exact");

  EXPECT_TRUE(until("exact", "drop_encoding", [&] {
    p.left.publish(textured(next(), "cam_left", 0, kW, kH, "32FC1"));
    p.right.publish(textured(last_t_, "cam_right", 6));
  }));
  expectAlive("exact");
  EXPECT_TRUE(until("exact", "drop_size_mismatch", [&] {
    p.left.publish(textured(next(), "cam_left", 0, kW / 2, kH / 2));
    p.right.publish(textured(last_t_, "cam_right", 6));
  }));
  expectAlive("exact");
  EXPECT_TRUE(until("exact", "drop_black", [&] {
    p.left.publish(textured(next(), "cam_left", 0, kW, kH, "mono8", 0));
    p.right.publish(textured(last_t_, "cam_right", 0, kW, kH, "mono8", 0));
  }));
  expectAlive("exact");
  EXPECT_TRUE(until("exact", "drop_saturated", [&] {
    p.left.publish(textured(next(), "cam_left", 0, kW, kH, "mono8", 255));
    p.right.publish(textured(last_t_, "cam_right", 0, kW, kH, "mono8", 255));
  }));
  expectAlive("exact");
  EXPECT_TRUE(until("exact", "drop_timestamp", [&] { pair("exact", last_t_ - 1.0, last_t_ - 1.0, 1); }));
  expectAlive("exact");
  EXPECT_TRUE(until("exact", "drop_unsynchronised", [&] {
    p.left.publish(textured(next(), "cam_left", 0));  // left only: never paired
  }));
  expectAlive("exact");

  // Approximate sync: a pair 50 ms apart is rejected as unsynchronised by the front-end.
  Pubs& a = pubs_["approx"];
  a.left_info.publish(info("cam_left", false));
  a.right_info.publish(info("cam_right", true));
  ros::WallDuration(0.3).sleep();
  expectAlive("approx");
  EXPECT_TRUE(until("approx", "drop_unsynchronised", [&] { pair("approx", next(), last_t_ + 0.02, 1); }));
  expectAlive("approx");

  // Invalid parameters: the nodelet reports ERROR and subscribes to nothing.
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(5.0);
  while (diag_.level("badparam/visual:") < 0 && ros::WallTime::now() < end) {
    ros::WallDuration(0.1).sleep();
    ros::spinOnce();
  }
  EXPECT_EQ(diag_.level("badparam/visual:"), 2);
  EXPECT_EQ(ros::topic::waitForMessage<dynamic_fusion_slam::SensorMeasurement>(
                "/badparam/measurements", nh_, ros::Duration(0.5)),
            nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "visual_bad_input_tester");
  return RUN_ALL_TESTS();
}
