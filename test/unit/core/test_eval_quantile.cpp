// Tests of the project's one quantile (core::eval::quantile) against hand-computed values.
#include "dynamic_fusion_slam/core/eval/quantile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

using dynamic_fusion_slam::core::eval::quantile;
using dynamic_fusion_slam::core::eval::quantileOfSorted;

TEST(EvalQuantile, EmptyOrNanQuantileIsNan) {
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
  EXPECT_TRUE(std::isnan(quantileOfSorted({}, 0.0)));
  EXPECT_TRUE(std::isnan(quantile({1.0, 2.0}, std::numeric_limits<double>::quiet_NaN())));
}

TEST(EvalQuantile, SingleValueIsEveryQuantile) {
  for (double q : {0.0, 0.3, 0.5, 0.99, 1.0}) EXPECT_DOUBLE_EQ(quantile({4.5}, q), 4.5);
}

TEST(EvalQuantile, MedianOfOddAndEvenCounts) {
  // Unsorted input: the function sorts its copy.
  EXPECT_DOUBLE_EQ(quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
  // Even count: the mean of the two middle values, (2 + 10) / 2.
  EXPECT_DOUBLE_EQ(quantile({10.0, 1.0, 2.0, 20.0}, 0.5), 6.0);
}

TEST(EvalQuantile, LinearBetweenOrderStatistics) {
  // 0, 10, 20, 30, 40: p = q * 4. q = 0.1 -> p = 0.4 -> 4; q = 0.99 -> p = 3.96 -> 39.6.
  const std::vector<double> v{40.0, 0.0, 30.0, 10.0, 20.0};
  EXPECT_NEAR(quantile(v, 0.1), 4.0, 1e-12);
  EXPECT_NEAR(quantile(v, 0.99), 39.6, 1e-12);
  EXPECT_NEAR(quantile(v, 0.75), 30.0, 1e-12);
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 40.0);
}

TEST(EvalQuantile, OutOfRangeQuantileIsClamped) {
  const std::vector<double> v{1.0, 2.0, 3.0};
  EXPECT_DOUBLE_EQ(quantile(v, -0.5), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 1.5), 3.0);
}

TEST(EvalQuantile, SortedFormAgreesWithTheSortingForm) {
  const std::vector<double> sorted{0.5, 1.5, 1.5, 2.0, 7.0, 9.0};
  const std::vector<double> shuffled{9.0, 1.5, 0.5, 7.0, 2.0, 1.5};
  for (double q : {0.0, 0.2, 0.5, 0.9, 0.99, 1.0}) {
    EXPECT_DOUBLE_EQ(quantileOfSorted(sorted, q), quantile(shuffled, q));
  }
}
