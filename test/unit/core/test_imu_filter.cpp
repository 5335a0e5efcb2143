// IMU filter: spike gate (replace, drop, flag; per axis and on norms), regime changes, stamps
// (gaps, bursts, order), non-finite and absurd samples, debiasing, noise statistics; real EuRoC.
#include "dynamic_fusion_slam/core/imu/imu_filter.h"

#include "core/euroc_imu_loader.h"
#include "test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using namespace dynamic_fusion_slam::core;

namespace {

struct NoisyImu {
  std::mt19937 rng{11};
  std::normal_distribution<double> n01{0.0, 1.0};
  double sg = 0.01, sa = 0.05;
  ImuSample at(double t, const Vec3& w = Vec3::Zero(), const Vec3& f = Vec3(0, 0, kGravity)) {
    ImuSample s;
    s.t = t;
    s.gyro = w + sg * Vec3(n01(rng), n01(rng), n01(rng));
    s.accel = f + sa * Vec3(n01(rng), n01(rng), n01(rng));
    return s;
  }
};

}  // namespace

TEST(ImuFilter, CleanStreamPassesWithRateAndNoise) {
  ImuFilter filter;
  NoisyImu imu;
  for (int k = 0; k < 400; ++k) {
    const ImuFilterResult r = filter.process(imu.at(k * 0.005));
    EXPECT_EQ(r.verdict, ImuVerdict::Accepted) << k;
    EXPECT_FALSE(r.gap_before);
    EXPECT_FALSE(r.burst);
  }
  const ImuHealth h = filter.health();
  EXPECT_EQ(h.total, 400);
  EXPECT_EQ(h.usable, 400);
  EXPECT_EQ(h.spikes + h.dropped + h.gaps + h.bursts, 0);
  EXPECT_NEAR(h.rate_hz, 200.0, 1e-6);
  EXPECT_EQ(h.window_samples, 200);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(h.gyro_std[a], 0.01, 0.0015);
    EXPECT_NEAR(h.gyro_noise[a], 0.01, 0.0015);
    EXPECT_NEAR(h.accel_std[a], 0.05, 0.0075);
    EXPECT_NEAR(h.accel_noise[a], 0.05, 0.0075);
  }
  EXPECT_NEAR(h.accel_mean.z(), kGravity, 0.02);
}

TEST(ImuFilter, NoiseFromDifferencesIgnoresSlowMotion) {
  ImuFilter filter;
  NoisyImu imu;
  for (int k = 0; k < 200; ++k) {
    const double t = k * 0.005;
    filter.process(imu.at(t, Vec3(0, 0, 1.0 * std::sin(2.0 * M_PI * t)),
                          Vec3(0, 0, kGravity + 2.0 * std::cos(2.0 * M_PI * t))));
  }
  const ImuHealth h = filter.health();
  EXPECT_GT(h.gyro_std.z(), 0.5);   // the motion
  EXPECT_NEAR(h.gyro_noise.z(), 0.01, 0.0015);  // the noise
  EXPECT_GT(h.accel_std.z(), 1.0);
  EXPECT_NEAR(h.accel_noise.z(), 0.05, 0.0075);
}

TEST(ImuFilter, SpikeIsReplacedByTheMedian) {
  ImuFilter filter;
  NoisyImu imu;
  for (int k = 0; k < 20; ++k) filter.process(imu.at(k * 0.005, Vec3(0.3, 0, 0)));
  ImuSample spike = imu.at(20 * 0.005, Vec3(0.3, 0, 0));
  spike.gyro.y() = 4.0;
  spike.accel.z() = 40.0;
  const ImuFilterResult r = filter.process(spike);
  EXPECT_EQ(r.verdict, ImuVerdict::Replaced);
  EXPECT_TRUE(r.gyro_spike);
  EXPECT_TRUE(r.accel_spike);
  EXPECT_NEAR(r.sample.gyro.y(), 0.0, 0.03);
  EXPECT_NEAR(r.sample.gyro.x(), 0.3, 0.03);
  EXPECT_NEAR(r.sample.accel.z(), kGravity, 0.1);
  EXPECT_NEAR(r.sample.t, spike.t, 0.0);
  // The next normal sample passes.
  EXPECT_EQ(filter.process(imu.at(21 * 0.005, Vec3(0.3, 0, 0))).verdict, ImuVerdict::Accepted);
  const ImuHealth h = filter.health();
  EXPECT_EQ(h.spikes, 1);
  EXPECT_EQ(h.replaced, 1);
  EXPECT_EQ(h.dropped, 0);
  EXPECT_LT(h.gyro_std.y(), 0.02);  // the replaced value is what the statistics see
}

TEST(ImuFilter, DropAndFlagActionsAndNormGate) {
  for (const SpikeAction action : {SpikeAction::Drop, SpikeAction::Flag}) {
    for (const bool per_axis : {true, false}) {
      ImuFilterOptions o;
      o.spike_action = action;
      o.gate_per_axis = per_axis;
      ASSERT_EQ(o.validate(), "");
      ImuFilter filter(o);
      NoisyImu imu;
      for (int k = 0; k < 20; ++k) filter.process(imu.at(k * 0.005));
      ImuSample spike = imu.at(0.1);
      spike.accel.x() = 30.0;
      const ImuFilterResult r = filter.process(spike);
      EXPECT_EQ(r.verdict, action == SpikeAction::Drop ? ImuVerdict::DroppedSpike : ImuVerdict::Flagged);
      EXPECT_TRUE(r.accel_spike);
      EXPECT_FALSE(r.gyro_spike);
      if (action == SpikeAction::Flag) {
        EXPECT_EQ(r.sample.accel.x(), 30.0);
      }
      EXPECT_EQ(filter.health().spikes, 1);
    }
  }
}

TEST(ImuFilter, LastingChangeIsAcceptedAfterHalfTheWindow) {
  ImuFilter filter;  // window 15
  NoisyImu imu;
  for (int k = 0; k < 20; ++k) filter.process(imu.at(k * 0.005));
  int replaced = 0;
  for (int k = 20; k < 40; ++k) {
    const ImuFilterResult r = filter.process(imu.at(k * 0.005, Vec3(0, 0, 2.0)));
    if (r.verdict == ImuVerdict::Replaced) ++replaced;
    if (k >= 30) {
      EXPECT_EQ(r.verdict, ImuVerdict::Accepted) << k;
    }
  }
  EXPECT_LE(replaced, 8);  // at most half the window
  EXPECT_GE(replaced, 1);
}

TEST(ImuFilter, GapsBurstsAndStampOrder) {
  ImuFilter filter;
  NoisyImu imu;
  for (int k = 0; k < 10; ++k) filter.process(imu.at(k * 0.005));
  ImuFilterResult r = filter.process(imu.at(0.045 + 0.030));  // 30 ms gap
  EXPECT_TRUE(r.gap_before);
  EXPECT_NEAR(r.dt, 0.030, 1e-12);
  EXPECT_EQ(r.verdict, ImuVerdict::Accepted);
  r = filter.process(imu.at(0.0755));  // 0.5 ms later: a burst
  EXPECT_TRUE(r.burst);
  EXPECT_EQ(filter.process(imu.at(0.0755)).verdict, ImuVerdict::DroppedDuplicate);
  EXPECT_EQ(filter.process(imu.at(0.01)).verdict, ImuVerdict::DroppedOutOfOrder);
  EXPECT_EQ(filter.process(imu.at(0.0805)).verdict, ImuVerdict::Accepted);
  const ImuHealth h = filter.health();
  EXPECT_EQ(h.gaps, 1);
  EXPECT_EQ(h.bursts, 1);
  EXPECT_EQ(h.out_of_order, 2);
  EXPECT_NEAR(h.max_interval, 0.030, 1e-12);
  EXPECT_NEAR(h.last_stamp, 0.0805, 1e-12);
}

TEST(ImuFilter, EstimatesThePeriodWhenNoneIsGiven) {
  ImuFilterOptions o;
  o.nominal_period = 0.0;
  ImuFilter filter(o);
  NoisyImu imu;
  for (int k = 0; k < 20; ++k) EXPECT_FALSE(filter.process(imu.at(k * 0.01)).gap_before);
  EXPECT_TRUE(filter.process(imu.at(0.19 + 0.05)).gap_before);
  EXPECT_NEAR(filter.health().rate_hz, 100.0, 1e-6);
}

TEST(ImuFilter, NonFiniteAndAbsurdAreDroppedWithoutHarm) {
  ImuFilter filter;
  NoisyImu imu;
  for (int k = 0; k < 10; ++k) filter.process(imu.at(k * 0.005));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ImuSample s = imu.at(0.05);
  s.gyro.x() = nan;
  EXPECT_EQ(filter.process(s).verdict, ImuVerdict::DroppedNonFinite);
  s = imu.at(0.05);
  s.t = std::numeric_limits<double>::infinity();
  EXPECT_EQ(filter.process(s).verdict, ImuVerdict::DroppedNonFinite);
  s = imu.at(0.05);
  s.accel.z() = 1e4;
  EXPECT_EQ(filter.process(s).verdict, ImuVerdict::DroppedAbsurd);
  // Dropped samples do not move the stamp: the next sample is in order.
  const ImuFilterResult r = filter.process(imu.at(0.05));
  EXPECT_EQ(r.verdict, ImuVerdict::Accepted);
  const ImuHealth h = filter.health();
  EXPECT_EQ(h.non_finite, 2);
  EXPECT_EQ(h.absurd, 1);
  EXPECT_EQ(h.dropped, 3);
  EXPECT_TRUE(h.gyro_std.allFinite());
  EXPECT_TRUE(h.accel_mean.allFinite());
  EXPECT_STREQ(imuVerdictName(ImuVerdict::DroppedAbsurd), "dropped_absurd");
}

TEST(ImuFilter, DebiasesTheOutput) {
  ImuFilter filter;
  filter.setBiases(Vec3(0.01, 0.02, 0.03), Vec3(0.1, 0.2, 0.3));
  ImuSample s;
  s.t = 1.0;
  s.gyro = Vec3(0.5, 0.5, 0.5);
  s.accel = Vec3(1, 2, 3);
  const ImuFilterResult r = filter.process(s);
  EXPECT_NEAR((r.sample.gyro - Vec3(0.49, 0.48, 0.47)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((r.sample.accel - Vec3(0.9, 1.8, 2.7)).norm(), 0.0, 1e-15);
  // Raw statistics (the biases are not part of the signal's spread).
  EXPECT_NEAR(filter.health().gyro_mean.x(), 0.5, 1e-15);
  filter.setBiases(Vec3::Constant(std::numeric_limits<double>::quiet_NaN()), Vec3::Zero());
  s.t = 1.005;
  EXPECT_TRUE(filter.process(s).sample.gyro.allFinite());
}

TEST(ImuFilter, OptionsValidate) {
  ImuFilterOptions o;
  EXPECT_EQ(o.validate(), "");
  o.spike_window = 2;
  o.gap_factor = 0.5;
  o.stats_window = 1;
  const std::string e = o.validate();
  EXPECT_NE(e.find("spike_window"), std::string::npos);
  EXPECT_NE(e.find("gap_factor"), std::string::npos);
  EXPECT_NE(e.find("stats_window"), std::string::npos);
}

TEST(ImuFilter, RealEurocStreamIsCleanAt200Hz) {
  DFS_REQUIRE_DATA("euroc_v1_02_imu_gt");
  const std::string csv = dfs_test::dataPath("euroc_v1_02_imu_gt/imu0/data.csv");
  std::vector<ImuSample> samples;
  std::string why;
  ASSERT_TRUE(dfs_test::euroc::loadImuCsv(csv, dfs_test::euroc::firstStampNs(csv), &samples, &why)) << why;
  ImuFilter filter;
  for (const ImuSample& s : samples) filter.process(s);
  const ImuHealth h = filter.health();
  std::printf("[ImuFilter EuRoC] %lld samples, rate %.2f Hz, gaps %lld, bursts %lld, spikes %lld; "
              "noise (last %d samples) gyro %.4f %.4f %.4f rad/s accel %.4f %.4f %.4f m/s^2\n",
              static_cast<long long>(h.total), h.rate_hz, static_cast<long long>(h.gaps),
              static_cast<long long>(h.bursts), static_cast<long long>(h.spikes), h.window_samples,
              h.gyro_noise.x(), h.gyro_noise.y(), h.gyro_noise.z(), h.accel_noise.x(),
              h.accel_noise.y(), h.accel_noise.z());
  EXPECT_EQ(h.usable, h.total);
  EXPECT_NEAR(h.rate_hz, 200.0, 0.5);
  EXPECT_EQ(h.gaps, 0);
  EXPECT_EQ(h.bursts, 0);
  // The rotor vibration of the MAV is real signal, not spikes: the defaults leave it alone.
  EXPECT_LE(static_cast<double>(h.spikes), 0.001 * static_cast<double>(h.total));
  // The ADIS16448's white noise at 200 Hz would be 1.7e-4 * sqrt(200) = 2.4e-3 rad/s and
  // 2.0e-3 * sqrt(200) = 0.028 m/s^2; the high-frequency content measured is the vibration.
  EXPECT_GT(h.gyro_noise.minCoeff(), 2e-3);
  EXPECT_GT(h.accel_noise.minCoeff(), 0.028);
  EXPECT_LT(h.gyro_noise.maxCoeff(), 0.5);
  EXPECT_LT(h.accel_noise.maxCoeff(), 5.0);
}
