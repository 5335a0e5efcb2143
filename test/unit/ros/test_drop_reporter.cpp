// DropReporter: counts and last reasons per key, reported as drop_<key> in key order with a
// WARN summary only when something was dropped.
#include "dynamic_fusion_slam/ros/drop_reporter.h"

#include <gtest/gtest.h>

#include <vector>

using dynamic_fusion_slam::DropReporter;

TEST(DropReporter, NothingDroppedReportsNothing) {
  DropReporter d;
  diagnostic_updater::DiagnosticStatusWrapper stat;
  stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "tracking");
  d.report(stat, "sweeps dropped");
  EXPECT_EQ(stat.level, diagnostic_msgs::DiagnosticStatus::OK);
  EXPECT_EQ(stat.message, "tracking");
  EXPECT_TRUE(stat.values.empty());
  EXPECT_EQ(d.count("empty"), 0);
}

TEST(DropReporter, CountsLastReasonKeyOrderAndWarn) {
  DropReporter d;
  d.add("timestamp_backwards", "stamp older than the previous sweep's");
  d.add("empty", "cloud without points");
  d.add("empty", "no points at all");
  EXPECT_EQ(d.count("empty"), 2);
  EXPECT_EQ(d.count("timestamp_backwards"), 1);
  EXPECT_EQ(d.count("all_nan"), 0);
  diagnostic_updater::DiagnosticStatusWrapper stat;
  stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "tracking");
  stat.add("sweeps", "10");
  d.report(stat, "sweeps dropped");
  EXPECT_EQ(stat.level, diagnostic_msgs::DiagnosticStatus::WARN);
  EXPECT_NE(stat.message.find("sweeps dropped"), std::string::npos);
  ASSERT_EQ(stat.values.size(), 3u);
  EXPECT_EQ(stat.values[0].key, "sweeps");  // the nodelet's own keys stay first
  EXPECT_EQ(stat.values[1].key, "drop_empty");
  EXPECT_EQ(stat.values[1].value, "2 dropped, last: no points at all");
  EXPECT_EQ(stat.values[2].key, "drop_timestamp_backwards");
  EXPECT_EQ(stat.values[2].value, "1 dropped, last: stamp older than the previous sweep's");
}

TEST(DropReporter, ErrorSummaryIsNotLowered) {
  DropReporter d;
  d.add("tf", "no transform");
  diagnostic_updater::DiagnosticStatusWrapper stat;
  stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid");
  d.report(stat, "frames dropped");
  EXPECT_EQ(stat.level, diagnostic_msgs::DiagnosticStatus::ERROR);
}

TEST(DropReporter, DropKeyOfTakesTheFirstMatchingRule) {
  using dynamic_fusion_slam::dropKeyOf;
  const std::vector<dynamic_fusion_slam::DropRule> rules = {
      {"duplicate", "timestamp_duplicate"}, {"stamp", "timestamp"}, {"empty", "empty"}};
  // Both "duplicate" and "stamp" occur: the earlier, more specific rule wins.
  EXPECT_EQ(dropKeyOf("duplicate stamp 12.5", rules), "timestamp_duplicate");
  EXPECT_EQ(dropKeyOf("stamp in the future", rules), "timestamp");
  EXPECT_EQ(dropKeyOf("empty cloud", rules), "empty");
  // Case matters, and a reason no rule names is "rejected".
  EXPECT_EQ(dropKeyOf("Empty cloud", rules), "rejected");
  EXPECT_EQ(dropKeyOf("", rules), "rejected");
  EXPECT_EQ(dropKeyOf("anything", {}), "rejected");
}
