// The straight-edge test: a long intensity step through (or beside) the feature along its
// epipolar line is found (10 of 10 here), also on a ramp. Its weakness, measured: on this smooth
// texture (std 20 grey levels, ~4 px blobs) it also fires on 3 of 10 patches without any edge, as
// often with an edge across the epipolar line (5 of 10: the texture) and on a short edge (+-8 of
// the +-30 px, 3 of 10): the mean step over its standard error assumes independent samples along
// the line, which correlated texture is not. The side test (min_side_t: the step must stand out
// against the slope 3 px beside it on one side) removes the ramps of shading and low-frequency
// texture (6 -> 3 of 10 here). Simulator, 20 s, hint from the true motion, flagged without ->
// with the side test: corridor (seed 101, a KLT tracker topped up every 2nd frame) crease
// (< 2 cm) features 85 -> 77 %, the others (> 6 cm) 20 -> 10 %; fresh FAST features every 3rd
// frame (seed 101) indoor_hall 33 -> 19 %, outdoor_park 34 -> 21 %.
#include "dynamic_fusion_slam/core/visual/straight_edge.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace v = dynamic_fusion_slam::core::visual;
using dynamic_fusion_slam::core::Vec3;

namespace {

/// Random blob texture (std ~20 grey levels) plus @p step added on the side n.(x - p) > 0 of the
/// line through @p p along @p dir, over @p half_length px either side of p (0: unbounded), plus
/// a ramp of @p ramp grey levels per px across the line (n.(x - p), clamped to +-60 px).
cv::Mat edgeImage(const cv::Point2f& p, const Eigen::Vector2d& dir, double step, double half_length, unsigned seed,
                  double ramp = 0.0) {
  cv::RNG rng(seed);
  cv::Mat noise(480 / 4, 640 / 4, CV_32FC1);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  cv::Mat tex;
  cv::resize(noise, tex, cv::Size(640, 480), 0, 0, cv::INTER_CUBIC);
  cv::Mat img(480, 640, CV_8UC1);
  const Eigen::Vector2d n(-dir.y(), dir.x());
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const Eigen::Vector2d q(x - p.x, y - p.y);
      const bool side = q.dot(n) > 0.0 && (half_length <= 0.0 || std::abs(q.dot(dir)) < half_length);
      const double across = std::max(-60.0, std::min(60.0, q.dot(n)));
      img.at<uchar>(y, x) = cv::saturate_cast<uchar>(110.0 + 20.0 * tex.at<float>(y, x) + (side ? step : 0.0) + ramp * across);
    }
  return img;
}

}  // namespace

TEST(VisualStraightEdge, FindsALongEdgeAlongTheEpipolarLineOnly) {
  const v::StraightEdgeOptions o;
  ASSERT_TRUE(o.validate().empty());
  const cv::Point2f p(400.f, 300.f);
  const Eigen::Vector2d along = Eigen::Vector2d(3.0, 1.0).normalized();
  const Eigen::Vector2d across(-along.y(), along.x());
  v::StraightEdgeOptions no_side = o;
  no_side.min_side_t = 0.0;
  int found = 0, textured = 0, crossed = 0, short_edge = 0, ramped = 0, ramped_edge = 0, ramped_no_side = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    // The edge 2 px beside the feature, the hint 2 deg off it.
    const cv::Point2f beside = p + cv::Point2f(static_cast<float>(2.0 * across.x()), static_cast<float>(2.0 * across.y()));
    const cv::Mat edge = edgeImage(beside, along, 25.0, 0.0, seed);
    const double a = 2.0 * M_PI / 180.0;
    const Eigen::Vector2d hint(std::cos(a) * along.x() - std::sin(a) * along.y(), std::sin(a) * along.x() + std::cos(a) * along.y());
    const Eigen::Vector2d d = v::straightEdgeDirection(edge, p, hint, o);
    if (d.squaredNorm() > 0.0 && std::abs(d.dot(along)) > std::cos(3.0 * M_PI / 180.0)) ++found;
    textured += v::straightEdgeDirection(edgeImage(p, along, 0.0, 0.0, seed), p, along, o).squaredNorm() > 0.0;
    crossed += v::straightEdgeDirection(edge, p, across, o).squaredNorm() > 0.0;
    short_edge += v::straightEdgeDirection(edgeImage(p, along, 10.0, 8.0, seed), p, along, o).squaredNorm() > 0.0;
    // A smooth ramp across the line (shading, low-frequency texture: 1.5 grey levels per px, a
    // 4.5-level step over the 3 px of the test) is no edge; the same ramp with the edge on it is.
    const cv::Mat ramp = edgeImage(p, along, 0.0, 0.0, seed, 1.5);
    ramped += v::straightEdgeDirection(ramp, p, along, o).squaredNorm() > 0.0;
    ramped_no_side += v::straightEdgeDirection(ramp, p, along, no_side).squaredNorm() > 0.0;
    ramped_edge += v::straightEdgeDirection(edgeImage(beside, along, 25.0, 0.0, seed, 1.5), p, hint, o).squaredNorm() > 0.0;
  }
  std::printf("of 10: found %d, texture only %d, across %d, short %d, ramp %d (without the side test %d), edge on a ramp %d\n",
              found, textured, crossed, short_edge, ramped, ramped_no_side, ramped_edge);
  EXPECT_GE(found, 9);
  EXPECT_GE(ramped_edge, 9);
  EXPECT_LE(ramped, textured);
  EXPECT_GE(ramped_no_side, ramped + 3);
  EXPECT_LE(textured, 3);
  EXPECT_LE(crossed, textured + 2);
  EXPECT_LE(short_edge, 5);
  // No hint (no motion), disabled or a wrong image: nothing.
  const cv::Mat edge = edgeImage(p, along, 25.0, 0.0, 1);
  EXPECT_EQ(v::straightEdgeDirection(edge, p, Eigen::Vector2d::Zero(), o).squaredNorm(), 0.0);
  v::StraightEdgeOptions off = o;
  off.enabled = false;
  EXPECT_EQ(v::straightEdgeDirection(edge, p, along, off).squaredNorm(), 0.0);
  EXPECT_EQ(v::straightEdgeDirection(cv::Mat(), p, along, o).squaredNorm(), 0.0);
}

TEST(VisualStraightEdge, EpipolarDirection) {
  v::PinholeIntrinsics K;
  K.fx = K.fy = 400.0;
  K.cx = 320.0;
  K.cy = 240.0;
  K.width = 640;
  K.height = 480;
  // Forward: outward from the principal point.
  const Eigen::Vector2d f = v::epipolarDirection(cv::Point2f(420.f, 240.f), Vec3(0, 0, 0.1), K, 0.005);
  EXPECT_NEAR(f.x(), 1.0, 1e-9);
  EXPECT_NEAR(f.y(), 0.0, 1e-9);
  // Sideways to +x: image points move to -u.
  const Eigen::Vector2d s = v::epipolarDirection(cv::Point2f(100.f, 100.f), Vec3(0.1, 0, 0), K, 0.005);
  EXPECT_NEAR(s.x(), -1.0, 1e-9);
  // Too little motion; at the epipole.
  EXPECT_EQ(v::epipolarDirection(cv::Point2f(420.f, 240.f), Vec3(0, 0, 0.001), K, 0.005).squaredNorm(), 0.0);
  EXPECT_EQ(v::epipolarDirection(cv::Point2f(320.f, 240.f), Vec3(0, 0, 0.1), K, 0.005).squaredNorm(), 0.0);
}
