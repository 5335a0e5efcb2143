// Tests of the tracking rate (core::eval) against hand-computed values.
#include "dynamic_fusion_slam/core/eval/tracking_rate.h"

#include <gtest/gtest.h>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::eval;

namespace {

/// Stamps 0, 0.125, ..., 10 s (exact in binary).
std::vector<double> grid() {
  std::vector<double> s;
  for (int k = 0; k <= 80; ++k) s.push_back(0.125 * k);
  return s;
}

std::vector<double> without(const std::vector<double>& s, double a, double b) {
  std::vector<double> out;
  for (double t : s) {
    if (!(t > a && t < b)) out.push_back(t);
  }
  return out;
}

TrackingOptions opts() {
  TrackingOptions o;
  o.gap_threshold = 0.3;
  return o;
}

}  // namespace

TEST(EvalTrackingRate, FullCoverageIsOne) {
  const TrackingResult r = trackingRate(grid(), grid(), {}, opts());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_DOUBLE_EQ(r.rate, 1.0);
  EXPECT_DOUBLE_EQ(r.span, 10.0);
  EXPECT_EQ(r.lost_gaps, 0u);
  EXPECT_EQ(r.valid_estimates, 81u);
}

TEST(EvalTrackingRate, AGapIsLostTime) {
  // estimates missing strictly inside (3, 5): a 2 s gap of a 10 s span
  const TrackingResult r = trackingRate(grid(), without(grid(), 3.0, 5.0), {}, opts());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_DOUBLE_EQ(r.lost_time, 2.0);
  EXPECT_DOUBLE_EQ(r.rate, 0.8);
  EXPECT_EQ(r.lost_gaps, 1u);
}

TEST(EvalTrackingRate, ShortGapsBelowTheThresholdAreNotLost) {
  // one missing frame: a 0.25 s gap < 0.3 s; two missing: 0.375 s > 0.3 s
  const std::vector<double> one = without(grid(), 2.0, 2.25);
  EXPECT_DOUBLE_EQ(trackingRate(grid(), one, {}, opts()).rate, 1.0);
  const std::vector<double> two = without(grid(), 2.0, 2.375);
  EXPECT_DOUBLE_EQ(trackingRate(grid(), two, {}, opts()).rate, 1.0 - 0.375 / 10.0);
}

TEST(EvalTrackingRate, LateStartAndEarlyEndCount) {
  std::vector<double> est;
  for (double t : grid()) {
    if (t >= 1.0 && t <= 9.5) est.push_back(t);
  }
  const TrackingResult r = trackingRate(grid(), est, {}, opts());
  EXPECT_DOUBLE_EQ(r.lost_time, 1.5);
  EXPECT_DOUBLE_EQ(r.rate, 0.85);
  EXPECT_EQ(r.lost_gaps, 2u);
}

TEST(EvalTrackingRate, LostFlagsAndStampToleranceMakeEstimatesInvalid) {
  const std::vector<double> est = grid();
  std::vector<bool> lost(est.size(), false);
  for (std::size_t k = 0; k < est.size(); ++k) lost[k] = est[k] > 7.0 && est[k] < 8.0;
  EXPECT_DOUBLE_EQ(trackingRate(grid(), est, lost, opts()).rate, 0.9);

  std::vector<double> shifted;
  for (double t : grid()) shifted.push_back(t + 0.05);  // 0.05 s off, max_dt 0.02
  const TrackingResult r = trackingRate(grid(), shifted, {}, opts());
  ASSERT_TRUE(r.ok);
  EXPECT_DOUBLE_EQ(r.rate, 0.0);
  TrackingOptions o = opts();
  o.time_offset = -0.05;
  EXPECT_DOUBLE_EQ(trackingRate(grid(), shifted, {}, o).rate, 1.0);
}

TEST(EvalTrackingRate, WindowClipsTheSpan) {
  TrackingOptions o = opts();
  o.t_begin = 2.0;
  o.t_end = 6.0;
  const TrackingResult r = trackingRate(grid(), without(grid(), 3.0, 5.0), {}, o);
  ASSERT_TRUE(r.ok);
  EXPECT_DOUBLE_EQ(r.span, 4.0);
  EXPECT_DOUBLE_EQ(r.rate, 0.5);
  o.t_begin = 4.0;
  o.t_end = 4.9;  // entirely inside the gap
  EXPECT_DOUBLE_EQ(trackingRate(grid(), without(grid(), 3.0, 5.0), {}, o).rate, 0.0);
}

TEST(EvalTrackingRate, BadInput) {
  EXPECT_NE(trackingRate({}, grid(), {}, opts()).error.find("empty"), std::string::npos);
  EXPECT_NE(trackingRate({1.0, 0.5}, grid(), {}, opts()).error.find("increasing"),
            std::string::npos);
  EXPECT_NE(trackingRate(grid(), grid(), {true}, opts()).error.find("lost flags"),
            std::string::npos);
  TrackingOptions o = opts();
  o.t_begin = 20.0;
  EXPECT_NE(trackingRate(grid(), grid(), {}, o).error.find("empty evaluation span"),
            std::string::npos);
  EXPECT_FALSE(trackingRate({1.0}, {1.0}, {}, opts()).ok);  // one pose: zero span
  o = opts();
  o.gap_threshold = 0.0;
  EXPECT_FALSE(trackingRate(grid(), grid(), {}, o).ok);
  // an empty estimate is a valid question with answer 0
  const TrackingResult none = trackingRate(grid(), {}, {}, opts());
  ASSERT_TRUE(none.ok);
  EXPECT_DOUBLE_EQ(none.rate, 0.0);
}
