// CameraInfo and Image conversions of the visual front-end: the simulator's camera_info gives
// back its calibration, zero/missing fields are refused, mono8 is shared without a copy,
// colour is converted, wrong encodings and broken layouts are refused with a reason.
#include "dynamic_fusion_slam/ros/sim_conversions.h"
#include "dynamic_fusion_slam/ros/visual_conversions.h"

#include <gtest/gtest.h>

#include <boost/make_shared.hpp>

namespace dfs = dynamic_fusion_slam;
namespace v = dynamic_fusion_slam::core::visual;

namespace {

sensor_msgs::ImagePtr image(int w, int h, const std::string& enc, int bpp) {
  auto m = boost::make_shared<sensor_msgs::Image>();
  m->width = w;
  m->height = h;
  m->encoding = enc;
  m->step = w * bpp;
  m->data.assign(static_cast<std::size_t>(m->step) * h, 77);
  return m;
}

TEST(VisualConversions, CameraInfoRoundTrip) {
  dfs::core::sim::CameraIntrinsics K;
  K.cx = 319.5;
  K.cy = 239.5;
  const auto right = dfs::sim_conversions::toCameraInfo(K, ros::Time(5), "cam_r", true);
  v::CameraCalibration c;
  ASSERT_EQ(dfs::conversions::calibrationFromMsg(right, &c), "");
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_DOUBLE_EQ(c.K[0], K.fx);
  EXPECT_DOUBLE_EQ(c.K[2], K.cx);
  EXPECT_DOUBLE_EQ(c.P[3], -K.fx * K.baseline);
  EXPECT_TRUE(c.isRectified());
  const auto left = dfs::sim_conversions::toCameraInfo(K, ros::Time(5), "cam_l", false);
  v::CameraCalibration cl;
  ASSERT_EQ(dfs::conversions::calibrationFromMsg(left, &cl), "");
  v::StereoRig rig;
  std::string why;
  ASSERT_TRUE(rig.configure(cl, c, &why)) << why;
  EXPECT_NEAR(rig.baseline(), K.baseline, 1e-12);
}

TEST(VisualConversions, ZeroOrBrokenCameraInfoIsRefused) {
  sensor_msgs::CameraInfo zero;
  zero.width = 640;
  zero.height = 480;
  v::CameraCalibration c;
  c.width = -7;  // untouched on failure
  EXPECT_NE(dfs::conversions::calibrationFromMsg(zero, &c), "");
  EXPECT_EQ(c.width, -7);
  dfs::core::sim::CameraIntrinsics K;
  auto bad = dfs::sim_conversions::toCameraInfo(K, ros::Time(1), "c", false);
  bad.width = 0;
  EXPECT_NE(dfs::conversions::calibrationFromMsg(bad, &c), "");
  // An uncalibrated driver's all-zero R means no rectification, not a singular rotation.
  auto no_r = dfs::sim_conversions::toCameraInfo(K, ros::Time(1), "c", false);
  no_r.R.fill(0.0);
  EXPECT_EQ(dfs::conversions::calibrationFromMsg(no_r, &c), "");
  EXPECT_DOUBLE_EQ(c.R[0], 1.0);
}

TEST(VisualConversions, Mono8IsSharedColourConvertedOthersRefused) {
  const sensor_msgs::ImageConstPtr mono = image(32, 24, "mono8", 1);
  std::string why;
  const auto m = dfs::conversions::monoImage(mono, &why);
  ASSERT_TRUE(m) << why;
  EXPECT_EQ(m->image.data, mono->data.data()) << "mono8 must not be copied";
  EXPECT_EQ(m->image.type(), CV_8UC1);
  const auto c = dfs::conversions::monoImage(image(32, 24, "bgr8", 3), &why);
  ASSERT_TRUE(c) << why;
  EXPECT_EQ(c->image.type(), CV_8UC1);
  EXPECT_EQ(c->image.at<std::uint8_t>(3, 3), 77);
  EXPECT_FALSE(dfs::conversions::monoImage(image(32, 24, "32FC1", 4), &why));
  EXPECT_EQ(why.rfind("encoding", 0), 0u) << why;
  auto broken = image(32, 24, "mono8", 1);
  broken->data.resize(10);
  EXPECT_FALSE(dfs::conversions::monoImage(broken, &why));
  EXPECT_EQ(why.rfind("size", 0), 0u) << why;
  EXPECT_FALSE(dfs::conversions::monoImage(image(0, 0, "mono8", 1), &why));
}

TEST(VisualConversions, DepthEncodings) {
  std::string why;
  const sensor_msgs::ImageConstPtr f = image(8, 6, "32FC1", 4);
  const auto d = dfs::conversions::depthImage(f, &why);
  ASSERT_TRUE(d) << why;
  EXPECT_EQ(d->image.type(), CV_32FC1);
  EXPECT_EQ(d->image.data, f->data.data());
  const auto mm = dfs::conversions::depthImage(image(8, 6, "16UC1", 2), &why);
  ASSERT_TRUE(mm) << why;
  EXPECT_EQ(mm->image.type(), CV_16UC1);
  EXPECT_FALSE(dfs::conversions::depthImage(image(8, 6, "mono8", 1), &why));
  EXPECT_FALSE(dfs::conversions::depthImage(image(8, 6, "rgb8", 3), &why));
}

}  // namespace
