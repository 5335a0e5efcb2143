// The latency summary the offline runner prints and the fusion nodelet puts on /diagnostics:
// count, mean, median and p99 linear between the order statistics, maximum.
#include "dynamic_fusion_slam/core/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <vector>

using namespace dynamic_fusion_slam::core;

TEST(PipelineLatency, SummaryByHand) {
  const LatencySummary none = summarise(std::vector<double>());
  EXPECT_EQ(none.count, 0u);
  EXPECT_EQ(none.median, 0.0);

  const LatencySummary s = summarise(std::vector<double>{4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);  // between 2 and 3
  EXPECT_NEAR(s.p99, 3.97, 1e-12);  // position 0.99 * 3 = 2.97: 3 + 0.97 * (4 - 3)
  EXPECT_DOUBLE_EQ(s.max, 4.0);

  // The records' overload gives the same figures.
  std::vector<LatencyRecord> records;
  for (double ms : {4.0, 1.0, 3.0, 2.0}) {
    LatencyRecord r;
    r.milliseconds = ms;
    records.push_back(r);
  }
  const LatencySummary from_records = summarise(records);
  EXPECT_EQ(from_records.count, s.count);
  EXPECT_DOUBLE_EQ(from_records.median, s.median);
  EXPECT_DOUBLE_EQ(from_records.p99, s.p99);
}
