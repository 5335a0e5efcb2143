// LidarOdometry: bad input never throws, never corrupts the map; fallbacks for missing
// fields; options validation; a moving sequence with motion distortion.
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"

#include "core/test_lidar_synthetic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <cstdlib>
#include <limits>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::lidar;

namespace {

struct Fixture : public ::testing::Test {
  void SetUp() override {
    opt.deskew = false;  // static sweeps
    odo.reset(new LidarOdometry(opt));
    sensor.noise = 0.003;
    good0 = dfs_test::simulateSweep(world, sensor, dfs_test::staticPose(Pose3::Identity()), 5.0);
    sensor.seed = 3;
    good1 = dfs_test::simulateSweep(world, sensor, dfs_test::staticPose(dfs_test::makePose(0.2, 0.05, 0, 0.02)), 5.1);
    ASSERT_TRUE(odo->process(good0).map_initialised);
    kf0 = odo->localMap().keyframeCount();
    planes0 = odo->localMap().planeCloud()->size();
    pose0 = odo->pose();
  }
  void expectUntouched() {
    EXPECT_EQ(odo->localMap().keyframeCount(), kf0);
    EXPECT_EQ(odo->localMap().planeCloud()->size(), planes0);
    EXPECT_TRUE(odo->pose().isApprox(pose0));
  }
  dfs_test::World world = dfs_test::roomWorld();
  dfs_test::SensorModel sensor;
  LidarOdometryOptions opt;
  std::unique_ptr<LidarOdometry> odo;
  LidarSweep good0, good1;
  std::size_t kf0 = 0, planes0 = 0;
  Pose3 pose0;
};

}  // namespace

TEST_F(Fixture, EmptySweep) {
  LidarSweep s;
  s.stamp = 5.1;
  const LidarResult r = odo->process(s);
  EXPECT_FALSE(r.valid);
  EXPECT_FALSE(r.measurement.valid);
  EXPECT_NE(r.reason.find("empty"), std::string::npos) << r.reason;
  expectUntouched();
}

TEST_F(Fixture, AllNaN) {
  LidarSweep s = good1;
  for (auto& p : s.points) p.x = std::numeric_limits<float>::quiet_NaN();
  const LidarResult r = odo->process(s);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("NaN"), std::string::npos) << r.reason;
  expectUntouched();
  // Inf too.
  for (auto& p : s.points) p.x = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(odo->process(s).valid);
  expectUntouched();
}

TEST_F(Fixture, AbsurdRanges) {
  LidarSweep s = good1;
  for (auto& p : s.points) {
    p.x *= 1e4f;
    p.y *= 1e4f;
    p.z *= 1e4f;
  }
  const LidarResult r = odo->process(s);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("out of range"), std::string::npos) << r.reason;
  expectUntouched();
}

TEST_F(Fixture, DuplicateAndNonMonotonicStamps) {
  LidarSweep s = good1;
  s.stamp = good0.stamp;
  LidarResult r = odo->process(s);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("duplicate"), std::string::npos) << r.reason;
  s.stamp = good0.stamp - 1.0;
  r = odo->process(s);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("non-monotonic"), std::string::npos) << r.reason;
  s.stamp = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(odo->process(s).valid);
  expectUntouched();
  // The next good sweep works and reports the 3 dropouts.
  r = odo->process(good1);
  ASSERT_TRUE(r.valid) << r.reason;
  EXPECT_EQ(r.measurement.quality.dropout_count, 3);
  EXPECT_NEAR(r.measurement.pose.translation().x(), 0.2, 0.01);
  EXPECT_NEAR(r.measurement.t_start, good0.stamp + 0.1 * 1799 / 1800, 1e-6);
}

TEST_F(Fixture, FrozenSweepDropped) {
  // A frozen driver republishes its last sweep with a new stamp: registered, it would report
  // "no motion" as confidently as a good registration.
  LidarSweep frozen = good0;
  frozen.stamp = good0.stamp + 0.1;
  LidarResult r = odo->process(frozen);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("frozen"), std::string::npos) << r.reason;
  frozen.stamp += 0.1;
  EXPECT_FALSE(odo->process(frozen).valid);  // still frozen
  expectUntouched();
  // One point different is a new sweep; the next good sweep works and reports the dropouts.
  LidarSweep moved = good1;
  moved.stamp = good0.stamp + 0.3;
  r = odo->process(moved);
  ASSERT_TRUE(r.valid) << r.reason;
  EXPECT_EQ(r.measurement.quality.dropout_count, 2);
  EXPECT_NEAR(r.measurement.pose.translation().x(), 0.2, 0.01);
  LidarSweep nudged = moved;
  nudged.stamp += 0.1;
  nudged.points[0].x += 1e-3f;
  EXPECT_NE(sweepHash(nudged), sweepHash(moved));
  EXPECT_TRUE(odo->process(nudged).valid);
  // Off: the identical sweep is registered as any other.
  LidarOdometryOptions off = opt;
  off.reject_frozen = false;
  LidarOdometry plain(off);
  ASSERT_TRUE(plain.process(good0).map_initialised);
  frozen.stamp = good0.stamp + 0.1;
  EXPECT_TRUE(plain.process(frozen).valid);
}

TEST_F(Fixture, MissingRingAndTimeFieldsUseFallbacks) {
  LidarSweep s = good1;
  s.has_ring = false;
  s.has_time = false;
  for (auto& p : s.points) {
    p.ring = 999;  // garbage that must not be read
    p.time = -5.f;
  }
  const LidarResult r = odo->process(s);
  ASSERT_TRUE(r.valid) << r.reason;
  EXPECT_TRUE(r.preprocess.ring_recovered);
  EXPECT_TRUE(r.preprocess.time_recovered);
  EXPECT_NE(r.note.find("ring"), std::string::npos);
  EXPECT_NEAR(r.measurement.pose.translation().x(), 0.2, 0.02);
}

TEST_F(Fixture, GarbageTimesAndRingsWithFieldsPresent) {
  LidarSweep s = good1;
  for (std::size_t i = 0; i < s.points.size(); i += 7) s.points[i].time = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < s.points.size(); i += 11) s.points[i].ring = 60000;
  const LidarResult r = odo->process(s);
  ASSERT_TRUE(r.valid) << r.reason;
  EXPECT_TRUE(r.preprocess.time_recovered);
  EXPECT_GT(r.preprocess.bad_ring, 0u);
}

TEST_F(Fixture, TooFewPointsAndFeatures) {
  LidarSweep s = good1;
  s.points.resize(50);
  const LidarResult r = odo->process(s);
  EXPECT_FALSE(r.valid);
  expectUntouched();
}

TEST_F(Fixture, BadPredictionAndImuIgnored) {
  Pose3 bad = Pose3::Identity();
  bad.matrix()(0, 0) = std::numeric_limits<double>::quiet_NaN();
  std::vector<ImuSample> imu(3);
  imu[0].t = 5.0;
  imu[1].t = 4.0;  // out of order
  imu[2].t = 6.0;
  LidarOdometryOptions o = opt;
  o.deskew = true;
  ASSERT_EQ(odo->setOptions(o), "");
  const LidarResult r = odo->process(good1, &imu, &bad);
  ASSERT_TRUE(r.valid) << r.reason;
  EXPECT_NE(r.note.find("prediction"), std::string::npos) << r.note;
  EXPECT_NE(r.note.find("IMU"), std::string::npos) << r.note;
}

TEST(LidarOdometryOptions, Validate) {
  LidarOdometryOptions o;
  EXPECT_EQ(o.validate(), "");
  o.preprocess.max_range = 0.1;
  o.features.edge_threshold = 0.01;
  o.registration.knn = 1;
  o.R_lidar_imu(0, 0) = 2.0;
  const std::string e = o.validate();
  EXPECT_NE(e.find("max_range"), std::string::npos);
  EXPECT_NE(e.find("threshold"), std::string::npos);
  EXPECT_NE(e.find("knn"), std::string::npos);
  EXPECT_NE(e.find("R_lidar_imu"), std::string::npos);
  LidarOdometry odo(o);
  const LidarResult r = odo.process(LidarSweep());
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("invalid options"), std::string::npos);
  EXPECT_NE(odo.setOptions(o), "");
}

TEST(LidarOdometrySequence, MovingSensorWithDistortionAndConstantVelocity) {
  // 1 m/s forward and 0.3 rad/s yaw during every sweep: distortion the deskew must remove.
  const auto world = dfs_test::roomWorld();
  dfs_test::SensorModel s;
  s.noise = 0.003;
  const double v = 1.0, w = 0.3;
  auto truth = [&](double t) { return dfs_test::makePose(-3.0 + v * t, -1.0, 0.0, w * t); };
  LidarOdometry odo;
  Pose3 first_end = Pose3::Identity();
  int valid = 0;
  double max_err = 0.0;
  for (int k = 0; k < 30; ++k) {
    const double t0 = 0.1 * k;
    s.seed = 10 + k;
    const auto sw = dfs_test::simulateSweep(world, s, [&](double tau) { return truth(t0 + tau); }, t0);
    const LidarResult r = odo.process(sw);
    const double t_end = t0 + 0.1 * 1799 / 1800;
    if (k == 0) {
      ASSERT_TRUE(r.map_initialised);
      first_end = truth(t_end);
      continue;
    }
    ASSERT_TRUE(r.valid) << k << ": " << r.reason;
    ++valid;
    const Pose3 expect = first_end.inverse() * truth(t_end);
    const double err = (expect.inverse() * r.pose_odom).translation().norm();
    max_err = std::max(max_err, err);
    if (std::getenv("DFS_VERBOSE")) std::printf("k %d err %.4f kf %d note %s\n", k, err, r.keyframe_added, r.note.c_str());
    EXPECT_LT(r.timing.total_ms, 1e4);
  }
  std::printf("sequence: %d valid sweeps, max position error %.4f m over %.2f m\n", valid, max_err, 2.9 * v);
  EXPECT_EQ(valid, 29);
  EXPECT_LT(max_err, 0.05);
  EXPECT_GE(odo.localMap().keyframeCount(), 2u);
}

namespace {

struct SequenceResult {
  int valid = 0;
  double max_err = 0.0;   ///< [m] position error of pose_odom against the truth
  int imu_refused = 0;    ///< sweeps whose note says the IMU deskew was refused
  int redeskewed = 0;     ///< sweeps whose note says the first sweep was re-deskewed
};

/// 20 sweeps at 1.2 m/s and 0.5 rad/s; @p gyro: 200 Hz gyro samples (LiDAR frame = IMU frame).
SequenceResult runSequence(bool deskew, bool gyro) {
  const auto world = dfs_test::roomWorld();
  dfs_test::SensorModel s;
  s.noise = 0.003;
  const double v = 1.2, w = 0.5;
  auto truth = [&](double t) { return dfs_test::makePose(-3.0 + v * t, -1.0, 0.0, w * t); };
  LidarOdometryOptions o;
  o.deskew = deskew;
  LidarOdometry odo(o);
  std::vector<ImuSample> imu;
  SequenceResult out;
  Pose3 first_end = Pose3::Identity();
  for (int k = 0; k < 20; ++k) {
    const double t0 = 0.1 * k;
    s.seed = 40 + k;
    const auto sw = dfs_test::simulateSweep(world, s, [&](double tau) { return truth(t0 + tau); }, t0);
    while (imu.empty() || imu.back().t < t0 + 0.1 - 1e-9) {
      ImuSample m;
      m.t = imu.empty() ? t0 - 0.05 : imu.back().t + 0.005;
      m.gyro = Vec3(0, 0, w);
      m.accel = Vec3(0, 0, 9.81);
      imu.push_back(m);
    }
    const LidarResult r = odo.process(sw, gyro ? &imu : nullptr);
    if (r.note.find("IMU deskew refused") != std::string::npos) ++out.imu_refused;
    if (r.note.find("re-deskewed") != std::string::npos) ++out.redeskewed;
    const double t_end = t0 + 0.1 * 1799 / 1800;
    if (k == 0) {
      first_end = truth(t_end);
      continue;
    }
    if (!r.valid) continue;
    ++out.valid;
    const Pose3 expect = first_end.inverse() * truth(t_end);
    out.max_err = std::max(out.max_err, (expect.inverse() * r.pose_odom).translation().norm());
  }
  return out;
}

}  // namespace

TEST(LidarOdometrySequence, GyroDeskewIncludingTheFirstSweepBeatsNoDeskew) {
  const SequenceResult imu = runSequence(true, true);
  const SequenceResult cv = runSequence(true, false);
  const SequenceResult raw = runSequence(false, false);
  std::printf("1.2 m/s, 0.5 rad/s: max position error gyro deskew %.4f m, constant velocity %.4f m, "
              "no deskew %.4f m\n", imu.max_err, cv.max_err, raw.max_err);
  EXPECT_EQ(imu.valid, 19);
  EXPECT_EQ(cv.valid, 19);
  EXPECT_EQ(imu.imu_refused, 0) << "the gyro covers every sweep: it must be used";
  // The first sweep (mapped before any velocity) is deskewed again, translation included,
  // with the gyro present as without it.
  EXPECT_EQ(imu.redeskewed, 1);
  EXPECT_EQ(cv.redeskewed, 1);
  EXPECT_LT(imu.max_err, 0.03);
  EXPECT_LT(cv.max_err, 0.03);
  EXPECT_GT(raw.max_err, imu.max_err);
}

namespace {
/// 0.5 m/s along x, accelerating at 2 m/s^2 from 0.5 s to 1.5 s (IMU frame = LiDAR frame, the
/// accelerometer measures it on top of gravity), 25 sweeps; max position error of pose_odom
/// and the number of sweeps whose note says the IMU velocity guess was used.
double runAcceleration(bool imu_velocity_guess, int* guessed) {
  const auto world = dfs_test::roomWorld();
  dfs_test::SensorModel s;
  s.noise = 0.003;
  const double a = 2.0;
  auto x = [&](double t) {
    const double ta = std::min(std::max(t - 0.5, 0.0), 1.0);
    return -3.0 + 0.5 * t + 0.5 * a * ta * ta + a * ta * std::max(t - 1.5, 0.0);
  };
  auto truth = [&](double t) { return dfs_test::makePose(x(t), -1.0, 0.0, 0.0); };
  LidarOdometryOptions o;
  o.imu_velocity_guess = imu_velocity_guess;
  LidarOdometry odo(o);
  std::vector<ImuSample> imu;
  Pose3 first_end = Pose3::Identity();
  double worst = 0.0;
  *guessed = 0;
  for (int k = 0; k < 25; ++k) {
    const double t0 = 0.1 * k;
    s.seed = 70 + k;
    const auto sw = dfs_test::simulateSweep(world, s, [&](double tau) { return truth(t0 + tau); }, t0);
    while (imu.empty() || imu.back().t < t0 + 0.1 - 1e-9) {
      ImuSample m;
      m.t = imu.empty() ? t0 - 0.05 : imu.back().t + 0.005;
      m.gyro = Vec3::Zero();
      m.accel = Vec3((m.t > 0.5 && m.t < 1.5) ? a : 0.0, 0, 9.81);
      imu.push_back(m);
    }
    const LidarResult r = odo.process(sw, &imu);
    if (r.note.find("IMU velocity guess") != std::string::npos) ++*guessed;
    const double t_end = t0 + 0.1 * 1799 / 1800;
    if (k == 0) {
      first_end = truth(t_end);
      continue;
    }
    if (!r.valid) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, ((first_end.inverse() * truth(t_end)).inverse() * r.pose_odom).translation().norm());
  }
  return worst;
}
}  // namespace

// The IMU velocity guess (off by default) adds the accelerometer's velocity change to the
// constant-velocity translation: used on every sweep once a velocity and the running mean
// exist, and no worse under a 2 m/s^2 acceleration.
TEST(LidarOdometrySequence, ImuVelocityGuessUnderAcceleration) {
  int guessed_on = 0, guessed_off = 0;
  const double on = runAcceleration(true, &guessed_on);
  const double off = runAcceleration(false, &guessed_off);
  std::printf("2 m/s^2: max position error with the IMU velocity guess %.4f m, constant velocity %.4f m\n", on,
              off);
  EXPECT_EQ(guessed_off, 0);
  EXPECT_GE(guessed_on, 20);
  EXPECT_LT(on, 0.03);
  EXPECT_LE(on, off + 0.002);
}

namespace {
/// 1 m/s along x for 10 sweeps, then the sensor is displaced by @p jump [m] along y between
/// two sweeps (the constant-velocity guess is off by that much), then 10 more sweeps.
/// Returns the worst position error after the jump (inf if a sweep was invalid).
double runJump(double jump, bool fine_start, std::string* notes) {
  const auto world = dfs_test::roomWorld();
  dfs_test::SensorModel s;
  s.noise = 0.003;
  auto truth = [&](double t) {
    return dfs_test::makePose(-3.0 + 1.0 * t, -1.0 + (t > 1.09995 ? jump : 0.0), 0.0, 0.0);
  };
  LidarOdometryOptions o;
  o.fine_start_with_guess = fine_start;
  LidarOdometry odo(o);
  Pose3 first_end = Pose3::Identity();
  double worst = 0.0;
  for (int k = 0; k < 21; ++k) {
    const double t0 = 0.1 * k;
    s.seed = 40 + k;
    const auto sw = dfs_test::simulateSweep(world, s, [&](double tau) { return truth(t0 + tau); }, t0);
    const LidarResult r = odo.process(sw);
    const double t_end = t0 + 0.1 * 1799 / 1800;
    if (k == 0) {
      first_end = truth(t_end);
      continue;
    }
    if (!r.note.empty()) *notes += r.note + "; ";
    if (!r.valid) return std::numeric_limits<double>::infinity();
    if (t0 > 1.05) {
      worst = std::max(worst, ((first_end.inverse() * truth(t_end)).inverse() * r.pose_odom).translation().norm());
    }
  }
  return worst;
}
}  // namespace

TEST(LidarOdometrySequence, FineStartFallsBackToCoarseToFineOnABadGuess) {
  // A sideways teleport between two sweeps: the constant-velocity guess is off by the jump for
  // one sweep and by the jump the other way for the next. 0.1 m is within the final gates; 0.25
  // m is beyond the final point-to-plane gate (0.15 m), where the fine start must notice (lost
  // inliers) and fall back. Either way it must end as well as the coarse schedule on every sweep.
  for (const double jump : {0.1, 0.25}) {
    std::string notes_fine, notes_coarse;
    const double fine = runJump(jump, true, &notes_fine);
    const double coarse = runJump(jump, false, &notes_coarse);
    std::printf("jump %.2f m: worst error after it %.4f m (fine start) / %.4f m (coarse-to-fine always)%s\n", jump,
                fine, coarse, notes_fine.find("coarse-to-fine again") != std::string::npos ? ", fell back" : "");
    // The teleport itself costs up to ~12 cm with either schedule (the next sweep's guess and
    // deskew are off by the jump as well); what is tested is that the fine start adds nothing.
    EXPECT_LT(coarse, 0.2) << notes_coarse;
    EXPECT_LT(fine, coarse + 0.01) << notes_fine;
    if (jump > 0.15) {
      EXPECT_NE(notes_fine.find("coarse-to-fine again"), std::string::npos) << notes_fine;
    }
  }
}

namespace {
struct GapResult {
  bool valid = false;     ///< the first sweep after the gap was registered
  double error = 0.0;     ///< [m] its position error against the truth
  double rot_error = 0.0; ///< [deg] its rotation error
  bool restarted = false; ///< it restarted the local map instead (lost after the gap)
  bool next_valid = false;  ///< the sweep after it was registered
  std::string note;
};
enum class GapImu { None, Full, Hole };
/// 0.8 m/s along x and 0.1 rad/s of yaw for 10 sweeps, then no sweep for @p gap seconds (a
/// dropout), then one sweep; the sensor moves on through the gap, or stands still from the gap
/// on when @p stop. Gyro at 200 Hz (LiDAR frame = IMU frame) as @p imu says: none, all of it,
/// or all but 0.5 s in the middle of the gap. @p max_bridged_gap as LidarOdometryOptions.
/// @p jump_y [m]: the sensor is displaced sideways by that much during the gap (no guess
/// knows it). One more sweep 0.1 s after the one after the gap.
GapResult runGap(double gap, bool stop, double max_bridged_gap, GapImu imu_mode = GapImu::Full,
                 double jump_y = 0.0) {
  const auto world = dfs_test::roomWorld();
  dfs_test::SensorModel s;
  s.noise = 0.003;
  const double t_stop = 1.0, yaw_rate = 0.1;
  auto truth = [&](double t) {
    const double tm = stop ? std::min(t, t_stop) : t;
    return dfs_test::makePose(-3.0 + 0.8 * tm, -1.0 + (t > 1.0 ? jump_y : 0.0), 0.0, yaw_rate * tm);
  };
  LidarOdometryOptions o;
  o.max_bridged_gap = max_bridged_gap;
  LidarOdometry odo(o);
  const double hole_start = 1.0 + 0.5 * gap - 0.25;
  std::vector<ImuSample> imu;
  for (double t = -0.05; t < 1.0 + gap + 0.2; t += 0.005) {
    if (imu_mode == GapImu::Hole && t > hole_start && t < hole_start + 0.5) continue;
    ImuSample m;
    m.t = t;
    m.gyro = Vec3(0, 0, stop && t > t_stop ? 0.0 : yaw_rate);
    m.accel = Vec3(0, 0, 9.81);
    imu.push_back(m);
  }
  Pose3 first_end = Pose3::Identity();
  GapResult out;
  for (int k = 0; k < 12; ++k) {
    const double t0 = k < 10 ? 0.1 * k : 0.9 + gap + 0.1 * (k - 10);
    s.seed = 60 + k;
    const auto sw = dfs_test::simulateSweep(world, s, [&](double tau) { return truth(t0 + tau); }, t0);
    const LidarResult r = odo.process(sw, imu_mode == GapImu::None ? nullptr : &imu);
    const double t_end = t0 + 0.1 * 1799 / 1800;
    if (k == 0) {
      EXPECT_TRUE(r.map_initialised && !r.map_restarted);
      first_end = truth(t_end);
      continue;
    }
    if (k < 10) {
      EXPECT_TRUE(r.valid) << k << ": " << r.reason;
      continue;
    }
    if (k == 11) {
      out.next_valid = r.valid;
      continue;
    }
    out.valid = r.valid;
    out.restarted = r.map_initialised && r.map_restarted;
    out.note = r.note + (r.valid ? "" : " / " + r.reason);
    const Pose3 e = (first_end.inverse() * truth(t_end)).inverse() * r.pose_odom;
    out.error = e.translation().norm();
    out.rot_error = logSO3(e.linear()).norm() * 180.0 / M_PI;
  }
  return out;
}
}  // namespace

TEST(LidarOdometrySequence, GapsAreBridgedAtTheLastVelocityAlongTheGyrosPath) {
  // After a 2.5 s dropout the sensor is 2 m further on and turned 14 degrees. Bridged at the
  // last step's velocity along the gyro's path the first sweep registers to the old map within
  // centimetres; from the standstill guess (the rule before, max_bridged_gap 0) it is 2 m off,
  // beyond what the registration can pull in.
  const GapResult bridged = runGap(2.5, false, 10.0);
  const GapResult before = runGap(2.5, false, 0.0);
  std::printf("2.5 s gap: bridged %s error %.3f m %.2f deg (%s); standstill guess %s error %.3f m (%s)\n",
              bridged.valid ? "valid" : "invalid", bridged.error, bridged.rot_error, bridged.note.c_str(),
              before.valid ? "valid" : "invalid", before.error, before.note.c_str());
  ASSERT_TRUE(bridged.valid) << bridged.note;
  EXPECT_LT(bridged.error, 0.03) << bridged.note;
  EXPECT_LT(bridged.rot_error, 0.3) << bridged.note;
  EXPECT_NE(bridged.note.find("bridged at the last step's velocity"), std::string::npos) << bridged.note;
  EXPECT_TRUE(!before.valid || before.error > 0.3) << before.note;
}

TEST(LidarOdometrySequence, TheStandstillGuessWinsAfterAGapTheSensorStoodStillIn) {
  // The sensor stopped when the sweeps dropped out: the bridged guess is 2 m ahead of it and
  // its registration slides into a wrong minimum with few inliers; the standstill guess's is
  // kept. The sweep was deskewed at the bridged velocity (8 cm over the sweep, wrongly), which
  // costs a few centimetres.
  const GapResult r = runGap(2.5, true, 10.0);
  std::printf("2.5 s gap, stopped: %s error %.3f m %.2f deg (%s)\n", r.valid ? "valid" : "invalid", r.error,
              r.rot_error, r.note.c_str());
  ASSERT_TRUE(r.valid) << r.note;
  EXPECT_LT(r.error, 0.06) << r.note;
  EXPECT_NE(r.note.find("from standstill"), std::string::npos) << r.note;
}

TEST(LidarOdometrySequence, AGapIsNotBridgedWithoutTheGyroOverAllOfIt) {
  // Without the gyro over the whole gap the rotation would be the last step's scaled to the
  // gap, its noise with it (on a simulated hall a 0.6 degree pitch of one 0.1 s step became
  // 16 degrees over 3.1 s): no bridge, the standstill guess as before.
  for (const GapImu mode : {GapImu::None, GapImu::Hole}) {
    const GapResult r = runGap(2.5, false, 10.0, mode);
    std::printf("2.5 s gap, %s: %s (%s)\n", mode == GapImu::None ? "no IMU" : "a 0.5 s hole in the IMU",
                r.valid ? "valid" : "invalid", r.note.c_str());
    EXPECT_EQ(r.note.find("bridged at the last step's velocity"), std::string::npos) << r.note;
    if (mode == GapImu::Hole) {
      EXPECT_NE(r.note.find("not bridged"), std::string::npos) << r.note;
    }
  }
}

TEST(LidarOdometrySequence, ASweepLostAfterAGapRestartsTheLocalMap) {
  // Displaced 3 m sideways during the gap: no guess knows it, the registrations keep too few
  // inliers (or move implausibly far). That sweep is no measurement; it restarts the local map
  // at its guessed pose, and the next sweep is measured against the new map.
  const GapResult r = runGap(2.5, false, 5.0, GapImu::Full, 3.0);
  std::printf("2.5 s gap, 3 m sideways: %s%s, next sweep %s (%s)\n", r.valid ? "valid" : "invalid",
              r.restarted ? ", map restarted" : "", r.next_valid ? "valid" : "invalid", r.note.c_str());
  EXPECT_FALSE(r.valid) << r.note;
  EXPECT_TRUE(r.restarted) << r.note;
  EXPECT_NE(r.note.find("lost after a gap"), std::string::npos) << r.note;
  EXPECT_TRUE(r.next_valid);
  // Without the rule (gap_min_inlier_fraction 0 is tested through the options' range only):
  LidarOdometryOptions o;
  o.gap_min_inlier_fraction = 1.5;
  EXPECT_NE(o.validate().find("gap_min_inlier_fraction"), std::string::npos);
}

TEST(LidarOdometry, ImuSamplesFromTakesTheBufferFromAStampOn) {
  std::deque<ImuSample> buffer;
  for (int i = 0; i < 10; ++i) {
    ImuSample s;
    s.t = 0.1 * i;
    buffer.push_back(s);
  }
  EXPECT_EQ(imuSamplesFrom(buffer, -std::numeric_limits<double>::infinity()).size(), 10u);
  const std::vector<ImuSample> tail = imuSamplesFrom(buffer, 0.45);
  ASSERT_EQ(tail.size(), 5u);
  EXPECT_DOUBLE_EQ(tail.front().t, 0.5);
  EXPECT_EQ(imuSamplesFrom(buffer, 0.5).size(), 5u);  // from the stamp on, inclusive
  EXPECT_TRUE(imuSamplesFrom(buffer, 2.0).empty());
  // Before the first sweep the odometry needs everything; after it, from max_time_gap before
  // the last sweep's end.
  LidarOdometry odo;
  EXPECT_EQ(odo.imuNeededFrom(), -std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(odo.imuBufferSeconds(), odo.options().max_bridged_gap + odo.options().max_time_gap);
}

TEST(LidarOdometry, AppendImuSampleKeepsNewerSamplesOverItsSpan) {
  std::deque<ImuSample> buffer;
  ImuSample s;
  for (int i = 0; i < 30; ++i) {  // stamps 0, 0.125, ..., 3.625 (exact in binary)
    s.t = 0.125 * i;
    EXPECT_TRUE(appendImuSample(&buffer, s, 1.0));
  }
  // 3.625 s is the newest: 2.625 s and later stay (1 s), the older ones are gone.
  ASSERT_EQ(buffer.size(), 9u);
  EXPECT_EQ(buffer.front().t, 2.625);
  // Duplicate and out-of-order stamps change nothing.
  s.t = 3.625;
  EXPECT_FALSE(appendImuSample(&buffer, s, 1.0));
  s.t = 3.0;
  EXPECT_FALSE(appendImuSample(&buffer, s, 1.0));
  EXPECT_EQ(buffer.size(), 9u);
  EXPECT_EQ(buffer.back().t, 3.625);
  // After a long hole two samples stay, whatever their age.
  s.t = 10.0;
  EXPECT_TRUE(appendImuSample(&buffer, s, 1.0));
  ASSERT_EQ(buffer.size(), 2u);
  EXPECT_EQ(buffer.front().t, 3.625);
}
