// Stereo depth on a rendered rectified pair, and RGB-D depth lookup, against the rendered depth.
#include "dynamic_fusion_slam/core/visual/stereo_matcher.h"

#include "dynamic_fusion_slam/core/visual/feature_tracker.h"
#include "test_visual_synthetic.h"

#include <gtest/gtest.h>

namespace v = dynamic_fusion_slam::core::visual;
namespace vs = dfs_test::visual_synth;
using dynamic_fusion_slam::core::Pose3;
using dynamic_fusion_slam::core::Vec3;

namespace {
std::vector<cv::Point2f> features(const cv::Mat& img) {
  v::FeatureTracker tr;
  tr.track(v::buildPyramid(img, 21, 3));
  tr.detect(img);
  return tr.points();
}
}  // namespace

TEST(VisualStereoMatcher, DepthFromDisparityMatchesTheRenderedDepth) {
  const vs::Room room;
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  const double B = 0.12;
  const Pose3 T_w_l = vs::poseYaw(0.2, Vec3(0.3, 0.1, 0.5));
  Pose3 T_l_r = Pose3::Identity();
  T_l_r.translation() = Vec3(B, 0, 0);
  cv::Mat depth;
  const cv::Mat left = vs::render(room, K, T_w_l, &depth);
  const cv::Mat right = vs::render(room, K, T_w_l * T_l_r);
  const std::vector<cv::Point2f> pts = features(left);
  ASSERT_GT(pts.size(), 150u);
  const v::StereoMatcher m;
  ASSERT_TRUE(m.options().validate().empty());
  const std::vector<v::DepthResult> d = m.match(left, right, pts, K, B);
  ASSERT_EQ(d.size(), pts.size());
  int ok = 0, good = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!d[i].ok) continue;
    ++ok;
    const float z_true = depth.at<float>(static_cast<int>(std::lround(pts[i].y)),
                                         static_cast<int>(std::lround(pts[i].x)));
    // Sub-pixel disparity: depth error well under the 1-px level (z^2 / (f B) per px).
    const double one_px = z_true * z_true / (K.fx * B);
    if (std::abs(d[i].point.z() - z_true) < 0.3 * one_px) ++good;
    EXPECT_NEAR(d[i].point.z(), K.fx * B / d[i].disparity, 1e-5 * d[i].point.z());
    EXPECT_GE(d[i].point.z(), m.options().min_depth_m);
  }
  EXPECT_GT(ok, static_cast<int>(0.8 * pts.size()));
  EXPECT_GT(good, static_cast<int>(0.9 * ok));

  // Identical images (zero disparity): nothing passes the disparity check.
  for (const v::DepthResult& r : m.match(left, left, pts, K, B)) EXPECT_FALSE(r.ok);
  // A depth range excluding the room rejects everything.
  v::StereoMatcherOptions near;
  near.max_depth_m = 0.5;
  for (const v::DepthResult& r : v::StereoMatcher(near).match(left, right, pts, K, B))
    EXPECT_FALSE(r.ok);
  // Bad inputs give all-false, no crash.
  EXPECT_FALSE(m.match(left, cv::Mat(), pts, K, B)[0].ok);
  EXPECT_FALSE(m.match(left, right, pts, K, 0.0)[0].ok);
  v::StereoMatcherOptions bad;
  bad.block_size = 4;
  EXPECT_NE(bad.validate().find("block_size"), std::string::npos);
}

TEST(VisualStereoMatcher, RgbdLookupRejectsHolesEdgesAndRange) {
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(2.0f));
  depth(cv::Rect(320, 0, 320, 480)).setTo(4.0f);  // depth edge at u = 320
  depth.at<float>(100, 100) = std::nanf("");
  depth.at<float>(200, 200) = 0.0f;
  const std::vector<cv::Point2f> pts{{50, 50},   {100, 100}, {201, 200}, {320, 240},
                                     {500, 240}, {0, 0},     {-5, 10}};
  v::StereoMatcherOptions o;
  o.max_depth_m = 3.0;
  const std::vector<v::DepthResult> d = v::StereoMatcher(o).lookupDepth(depth, pts, K);
  ASSERT_TRUE(d[0].ok);
  EXPECT_NEAR(d[0].point.z(), 2.0, 1e-6);
  EXPECT_NEAR(d[0].point.x(), (50 - K.cx) * 2.0 / K.fx, 1e-6);
  EXPECT_FALSE(d[1].ok);  // NaN
  EXPECT_FALSE(d[2].ok);  // next to a hole
  EXPECT_FALSE(d[3].ok);  // on the depth edge
  EXPECT_FALSE(d[4].ok);  // 4 m > max range
  EXPECT_FALSE(d[5].ok);  // border
  EXPECT_FALSE(d[6].ok);  // outside
  EXPECT_FALSE(v::StereoMatcher().lookupDepth(cv::Mat(), pts, K)[0].ok);
}
