// Image-quality figures against hand-computed values and the fault thresholds.
#include "dynamic_fusion_slam/core/visual/image_quality.h"

#include "test_visual_synthetic.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace v = dynamic_fusion_slam::core::visual;
namespace vs = dfs_test::visual_synth;

TEST(VisualImageQuality, EntropyLaplacianHashAndCoverageByHand) {
  const cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(90));
  EXPECT_DOUBLE_EQ(v::imageEntropy(flat), 0.0);
  EXPECT_DOUBLE_EQ(v::laplacianVariance(flat), 0.0);
  cv::Mat half = flat.clone();
  half(cv::Rect(0, 0, 50, 100)).setTo(200);
  EXPECT_NEAR(v::imageEntropy(half), 1.0, 1e-12);
  cv::Mat ramp(256, 256, CV_8UC1);  // every value 256 times: 8 bits
  for (int r = 0; r < 256; ++r)
    for (int c = 0; c < 256; ++c) ramp.at<uchar>(r, c) = static_cast<uchar>((r + c) % 256);
  EXPECT_NEAR(v::imageEntropy(ramp), 8.0, 1e-12);
  // Checkerboard of 0/255 single pixels: Laplacian (ksize 1: 4-neighbour) = +-1020 everywhere
  // inside, variance ~ 1020^2.
  cv::Mat checker(64, 64, CV_8UC1);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) checker.at<uchar>(r, c) = ((r + c) % 2) ? 255 : 0;
  EXPECT_GT(v::laplacianVariance(checker), 0.8 * 1020.0 * 1020.0);

  EXPECT_EQ(v::imageHash(half), v::imageHash(half.clone()));
  cv::Mat one = half.clone();
  one.at<uchar>(99, 99) ^= 1;
  EXPECT_NE(v::imageHash(half), v::imageHash(one));

  const std::vector<cv::Point2f> pts{{10, 10}, {20, 20}, {90, 10}, {-5, 3}, {500, 500}};
  EXPECT_DOUBLE_EQ(v::featureCoverage(pts, cv::Size(100, 100), 2, 2), 0.5);
  EXPECT_DOUBLE_EQ(v::featureCoverage({}, cv::Size(100, 100), 2, 2), 0.0);
}

TEST(VisualImageQuality, AnalyzerMeanSharesFrozenAndChange) {
  v::ImageQualityAnalyzer a;
  cv::Mat img(100, 100, CV_8UC1, cv::Scalar(100));
  img(cv::Rect(0, 0, 10, 100)).setTo(255);  // 10 % saturated
  img(cv::Rect(10, 0, 20, 100)).setTo(0);   // 20 % black
  v::ImageQuality q = a.analyze(img);
  EXPECT_NEAR(q.mean, 0.1 * 255 + 0.7 * 100, 1e-9);
  EXPECT_NEAR(q.saturated_share, 0.1, 1e-12);
  EXPECT_NEAR(q.black_share, 0.2, 1e-12);
  EXPECT_FALSE(q.frozen);
  EXPECT_DOUBLE_EQ(q.mean_change, 0.0);
  q = a.analyze(img.clone());
  EXPECT_TRUE(q.frozen);
  cv::Mat brighter = img + cv::Scalar(10);
  q = a.analyze(brighter);
  EXPECT_FALSE(q.frozen);
  EXPECT_NEAR(q.mean_change, 0.7 * 10 + 0.2 * 10, 1e-9);  // saturated pixels stay 255
  EXPECT_TRUE(a.analyze(cv::Mat::zeros(50, 50, CV_8UC1)).uniform());
  EXPECT_TRUE(v::ImageQualityOptions().validate().empty());
  v::ImageQualityOptions bad;
  bad.sample_stride = 0;
  EXPECT_FALSE(bad.validate().empty());
}

TEST(VisualImageQuality, FaultsCrossTheirThresholdsAndRecover) {
  const vs::Room room;
  const cv::Mat img = vs::render(room, vs::testIntrinsics(), vs::poseYaw(0.0, {0, 0, 0}));
  v::ImageQualityAnalyzer a;
  const v::ImageQuality good = a.analyze(img);
  EXPECT_FALSE(good.dark() || good.glare() || good.blurred() || good.lowTexture() || good.frozen);

  cv::Mat dark;
  img.convertTo(dark, -1, 0.05);
  const v::ImageQuality qd = a.analyze(dark);
  EXPECT_TRUE(qd.dark());
  EXPECT_TRUE(qd.lowTexture());
  EXPECT_LT(qd.mean_change, -v::kMaxIlluminationChange);

  cv::Mat glare = img.clone();
  glare(cv::Rect(0, 0, 400, 480)).setTo(255);
  const v::ImageQuality qg = a.analyze(glare);
  EXPECT_TRUE(qg.glare());
  EXPECT_TRUE(qg.lowTexture());

  cv::Mat blurred;
  cv::GaussianBlur(img, blurred, cv::Size(31, 31), 8.0);
  const v::ImageQuality qb = a.analyze(blurred);
  EXPECT_TRUE(qb.blurred());

  EXPECT_TRUE(a.analyze(blurred).frozen);
  const v::ImageQuality back = a.analyze(img);
  EXPECT_FALSE(back.dark() || back.glare() || back.blurred() || back.lowTexture() || back.frozen);
}
