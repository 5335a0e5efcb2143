// Tests of the recovery time after a fault (core::eval) on crafted error series.
#include "dynamic_fusion_slam/core/eval/recovery.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dynamic_fusion_slam::core::eval;

namespace {

struct Series {
  std::vector<double> t;
  std::vector<double> e;
};

/**
 * Frames at t = k s. Pre-fault (k < 50): errors alternate 1, 3 (mean 2, std 1, so the
 * envelope with k_sigma 3 is 5). Fault [50, 59]: error 100. After it: `post`.
 */
Series craft(const std::vector<double>& post) {
  Series s;
  for (int k = 0; k < 50; ++k) s.e.push_back(k % 2 == 0 ? 1.0 : 3.0);
  for (int k = 50; k < 60; ++k) s.e.push_back(100.0);
  for (double v : post) s.e.push_back(v);
  for (std::size_t k = 0; k < s.e.size(); ++k) s.t.push_back(static_cast<double>(k));
  return s;
}

RecoveryOptions opts() {
  RecoveryOptions o;
  o.pre_window_frames = 50;
  o.k_sigma = 3.0;
  o.min_margin = 0.0;
  o.hold_frames = 10;
  return o;
}

FaultWindow fault() {
  FaultWindow w;
  w.t0 = 50.0;
  w.t1 = 59.0;
  return w;
}

}  // namespace

TEST(EvalRecovery, FramesUntilBackInsideAndStaying) {
  // 60: 9, 61: 6, 62: 4, 63: 7 (leaves again), 64..83: 4.5 -> back at 64 for good
  std::vector<double> post{9, 6, 4, 7};
  for (int i = 0; i < 20; ++i) post.push_back(4.5);
  const Series s = craft(post);
  const RecoveryResult r = recoveryFrames(s.t, s.e, fault(), opts());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_DOUBLE_EQ(r.pre_mean, 2.0);
  EXPECT_DOUBLE_EQ(r.pre_std, 1.0);
  EXPECT_DOUBLE_EQ(r.envelope, 5.0);
  EXPECT_EQ(r.pre_frames, 50u);
  EXPECT_EQ(r.post_frames, 24u);
  EXPECT_EQ(r.recovery_frames, 4);
}

TEST(EvalRecovery, ImmediateRecoveryIsZero) {
  const Series s = craft(std::vector<double>(15, 2.0));
  EXPECT_EQ(recoveryFrames(s.t, s.e, fault(), opts()).recovery_frames, 0);
}

TEST(EvalRecovery, NeverRecoveringIsMinusOne) {
  const Series s = craft(std::vector<double>(30, 6.0));
  const RecoveryResult r = recoveryFrames(s.t, s.e, fault(), opts());
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.recovery_frames, -1);
  // back inside, but the series ends before the 10-frame hold completes
  std::vector<double> post(5, 6.0);
  for (int i = 0; i < 9; ++i) post.push_back(1.0);
  const Series s2 = craft(post);
  EXPECT_EQ(recoveryFrames(s2.t, s2.e, fault(), opts()).recovery_frames, -1);
  post.push_back(1.0);  // now the hold completes
  const Series s3 = craft(post);
  EXPECT_EQ(recoveryFrames(s3.t, s3.e, fault(), opts()).recovery_frames, 5);
}

TEST(EvalRecovery, NanAfterTheFaultCountsAsOutside) {
  std::vector<double> post{std::nan(""), std::nan(""), std::nan("")};
  for (int i = 0; i < 12; ++i) post.push_back(2.0);
  const Series s = craft(post);
  EXPECT_EQ(recoveryFrames(s.t, s.e, fault(), opts()).recovery_frames, 3);
}

TEST(EvalRecovery, PreWindowAndMarginShapeTheEnvelope) {
  Series s = craft(std::vector<double>(12, 5.5));
  // the last 10 pre-fault frames only: still alternating 1, 3
  RecoveryOptions o = opts();
  o.pre_window_frames = 10;
  o.min_pre_frames = 5;
  for (int k = 0; k < 40; ++k) s.e[static_cast<std::size_t>(k)] = 50.0;  // ignored
  RecoveryResult r = recoveryFrames(s.t, s.e, fault(), o);
  ASSERT_TRUE(r.ok);
  EXPECT_DOUBLE_EQ(r.envelope, 5.0);
  EXPECT_EQ(r.recovery_frames, -1);  // 5.5 > 5
  o.k_sigma = 1.0;
  o.min_margin = 3.6;  // envelope = 2 + max(1, 3.6) = 5.6
  r = recoveryFrames(s.t, s.e, fault(), o);
  EXPECT_DOUBLE_EQ(r.envelope, 5.6);
  EXPECT_EQ(r.recovery_frames, 0);
}

TEST(EvalRecovery, ExcludedWindowsStayOutOfTheEnvelope) {
  // An earlier fault at [40, 49] left errors of 20 there; post-fault errors 4.5.
  Series s = craft(std::vector<double>(12, 4.5));
  for (int k = 40; k < 50; ++k) s.e[static_cast<std::size_t>(k)] = 20.0;
  // Taken in: 40 frames alternating 1, 3 and 10 of 20: mean 5.6, variance
  // (20 * 4.6^2 + 20 * 2.6^2 + 10 * 14.4^2) / 50 = 52.64, envelope 5.6 + 3 * 7.255 = 27.37.
  RecoveryResult r = recoveryFrames(s.t, s.e, fault(), opts());
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.pre_mean, 5.6, 1e-12);
  EXPECT_NEAR(r.envelope, 5.6 + 3.0 * std::sqrt(52.64), 1e-9);
  EXPECT_EQ(r.excluded_frames, 0u);
  // Excluded: the envelope comes from frames 0..39 only (alternating 1, 3: 5), and 4.5 is
  // inside it; a post-fault 5.5 would not be.
  FaultWindow earlier;
  earlier.t0 = 40.0;
  earlier.t1 = 49.0;
  r = recoveryFrames(s.t, s.e, fault(), opts(), {earlier});
  ASSERT_TRUE(r.ok);
  EXPECT_DOUBLE_EQ(r.pre_mean, 2.0);
  EXPECT_DOUBLE_EQ(r.envelope, 5.0);
  EXPECT_EQ(r.pre_frames, 40u);
  EXPECT_EQ(r.excluded_frames, 10u);
  EXPECT_EQ(r.recovery_frames, 0);
  for (std::size_t k = 60; k < s.e.size(); ++k) s.e[k] = 5.5;
  EXPECT_EQ(recoveryFrames(s.t, s.e, fault(), opts(), {earlier}).recovery_frames, -1);
  // The window reaches further back for its frames: 10 frames from before the exclusion.
  RecoveryOptions o = opts();
  o.pre_window_frames = 10;
  r = recoveryFrames(s.t, s.e, fault(), o, {earlier});
  EXPECT_EQ(r.pre_frames, 10u);
  EXPECT_DOUBLE_EQ(r.envelope, 5.0);
  // A window after t0 (a later fault) changes nothing.
  FaultWindow later;
  later.t0 = 65.0;
  later.t1 = 66.0;
  EXPECT_DOUBLE_EQ(recoveryFrames(s.t, s.e, fault(), opts(), {earlier, later}).envelope, 5.0);
}

TEST(EvalRecovery, BadInput) {
  const Series s = craft(std::vector<double>(12, 2.0));
  FaultWindow early;
  early.t0 = 2.0;
  early.t1 = 3.0;
  EXPECT_NE(recoveryFrames(s.t, s.e, early, opts()).error.find("only 2 finite errors"),
            std::string::npos);
  FaultWindow backwards;
  backwards.t0 = 55.0;
  backwards.t1 = 52.0;
  EXPECT_FALSE(recoveryFrames(s.t, s.e, backwards, opts()).ok);
  std::vector<double> shorter(s.e.begin(), s.e.end() - 1);
  EXPECT_NE(recoveryFrames(s.t, shorter, fault(), opts()).error.find("differ"), std::string::npos);
  std::vector<double> unsorted = s.t;
  std::swap(unsorted[3], unsorted[4]);
  EXPECT_FALSE(recoveryFrames(unsorted, s.e, fault(), opts()).ok);
  RecoveryOptions bad = opts();
  bad.hold_frames = 0;
  EXPECT_FALSE(recoveryFrames(s.t, s.e, fault(), bad).ok);
  EXPECT_FALSE(recoveryFrames({}, {}, fault(), opts()).ok);
  // a fault after the series ends: ok, never recovered
  FaultWindow late;
  late.t0 = 500.0;
  late.t1 = 600.0;
  const RecoveryResult r = recoveryFrames(s.t, s.e, late, opts());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.recovery_frames, -1);
}

TEST(EvalRecovery, ParseFaultWindows) {
  std::vector<FaultWindow> w;
  std::string error;
  ASSERT_TRUE(parseFaultWindows("1.5:2,10:12.25", &w, &error)) << error;
  ASSERT_EQ(w.size(), 2u);
  EXPECT_DOUBLE_EQ(w[0].t0, 1.5);
  EXPECT_DOUBLE_EQ(w[1].t1, 12.25);
  EXPECT_FALSE(parseFaultWindows("3:2", &w, &error));
  EXPECT_NE(error.find("ends before"), std::string::npos);
  EXPECT_FALSE(parseFaultWindows("1-2", &w, &error));
  EXPECT_FALSE(parseFaultWindows("a:2", &w, &error));
  EXPECT_FALSE(parseFaultWindows("1:nan", &w, &error));
  EXPECT_FALSE(parseFaultWindows("", &w, &error));
}

TEST(EvalRecovery, AgainstAControlRun) {
  // After the fault the normal drift of this place is higher (a control run without the fault
  // has 8 there): 9 9 8.5 8.5 ... is back to normal at once against the control (margin 3),
  // never against the pre-fault envelope of 5.
  std::vector<double> post{9, 9};
  for (int i = 0; i < 20; ++i) post.push_back(8.5);
  const Series s = craft(post);
  std::vector<double> control(s.e.size(), 2.0);
  for (std::size_t k = 60; k < control.size(); ++k) control[k] = 8.0;
  const RecoveryResult plain = recoveryFrames(s.t, s.e, fault(), opts());
  ASSERT_TRUE(plain.ok) << plain.error;
  EXPECT_EQ(plain.recovery_frames, -1);
  const RecoveryResult r = recoveryFramesAgainst(s.t, s.e, control, fault(), opts());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_DOUBLE_EQ(r.margin, 3.0);
  EXPECT_DOUBLE_EQ(r.envelope, 5.0);
  EXPECT_EQ(r.recovery_frames, 0);
  // 12 above the control's 8 + 3 for the first three frames: recovery 3.
  std::vector<double> e = s.e;
  for (std::size_t k = 60; k < 63; ++k) e[k] = 12.0;
  EXPECT_EQ(recoveryFramesAgainst(s.t, e, control, fault(), opts()).recovery_frames, 3);
  // A frame the control has no value for is outside.
  std::vector<double> gap = control;
  gap[61] = std::nan("");
  EXPECT_EQ(recoveryFramesAgainst(s.t, s.e, gap, fault(), opts()).recovery_frames, 2);
  // Sizes must agree.
  std::vector<double> short_control(control.begin(), control.end() - 1);
  EXPECT_FALSE(recoveryFramesAgainst(s.t, s.e, short_control, fault(), opts()).ok);
}

TEST(EvalRecovery, ResampleNearestWithinTolerance) {
  const std::vector<double> from_t{0.0, 0.05, 0.10, 0.20};
  const std::vector<double> from_v{1.0, 2.0, 3.0, 4.0};
  const std::vector<double> t{-0.5, 0.01, 0.04, 0.075, 0.14, 0.16, 0.21, 1.0};
  const std::vector<double> v = resampleNearest(from_t, from_v, t, 0.025);
  ASSERT_EQ(v.size(), t.size());
  EXPECT_TRUE(std::isnan(v[0]));   // 0.5 s before the first
  EXPECT_DOUBLE_EQ(v[1], 1.0);
  EXPECT_DOUBLE_EQ(v[2], 2.0);
  EXPECT_DOUBLE_EQ(v[3], 2.0);     // 0.025 from both 0.05 and 0.10 (to rounding): the earlier
  EXPECT_TRUE(std::isnan(v[4]));   // 0.04 from 0.10, 0.06 from 0.20
  EXPECT_TRUE(std::isnan(v[5]));
  EXPECT_DOUBLE_EQ(v[6], 4.0);
  EXPECT_TRUE(std::isnan(v[7]));
  EXPECT_TRUE(std::isnan(resampleNearest({}, {}, t, 1.0)[3]));
  // An exact tie (binary fractions) goes to the earlier stamp.
  EXPECT_DOUBLE_EQ(resampleNearest({0.0, 0.5}, {1.0, 2.0}, {0.25}, 0.5)[0], 1.0);
}
