// Variance along a flagged degenerate direction, by hand.
#include "dynamic_fusion_slam/core/fusion/degeneracy_inflation.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core;

TEST(DegeneracyInflation, AddsVarianceAlongTheFlaggedDirectionOnly) {
  const Mat6 cov = Mat6::Identity() * 1e-4;
  QualityFigures q;
  q.degeneracy = 0.75;
  q.degenerate_direction = Vec3(2.0, 0.0, 0.0);  // normalised inside
  const Mat6 out = inflateDegenerateDirection(cov, q, 0.5, 1.0);
  // f = (0.75 - 0.5) / 0.5 = 0.5: 0.5 m^2 along x.
  EXPECT_NEAR(out(0, 0), 1e-4 + 0.5, 1e-12);
  EXPECT_NEAR(out(1, 1), 1e-4, 1e-15);
  EXPECT_NEAR(out(5, 5), 1e-4, 1e-15);
  // A diagonal direction: 0.5 * d d^T with d = (1, 1, 0) / sqrt(2).
  q.degenerate_direction = Vec3(1.0, 1.0, 0.0);
  const Mat6 diag = inflateDegenerateDirection(cov, q, 0.5, 1.0);
  EXPECT_NEAR(diag(0, 1), 0.25, 1e-12);
  EXPECT_NEAR(diag(1, 1), 1e-4 + 0.25, 1e-12);
  // Fully degenerate caps at sigma^2.
  q.degeneracy = 1.5;
  EXPECT_NEAR(inflateDegenerateDirection(cov, q, 0.5, 2.0)(0, 1), 2.0, 1e-12);
}

TEST(DegeneracyInflation, LeavesWellConstrainedOrBrokenFiguresAlone) {
  const Mat6 cov = Mat6::Identity() * 1e-4;
  QualityFigures q;
  q.degenerate_direction = Vec3::UnitX();
  q.degeneracy = 0.5;
  EXPECT_EQ(inflateDegenerateDirection(cov, q, 0.5, 1.0), cov);
  q.degeneracy = 0.9;
  q.degenerate_direction = Vec3::Zero();
  EXPECT_EQ(inflateDegenerateDirection(cov, q, 0.5, 1.0), cov);
  q.degenerate_direction = Vec3(NAN, 0, 0);
  EXPECT_EQ(inflateDegenerateDirection(cov, q, 0.5, 1.0), cov);
  q.degenerate_direction = Vec3::UnitX();
  q.degeneracy = NAN;
  EXPECT_EQ(inflateDegenerateDirection(cov, q, 0.5, 1.0), cov);
  q.degeneracy = 0.9;
  EXPECT_EQ(inflateDegenerateDirection(cov, q, 1.0, 1.0), cov);
}
