// The sliding-window estimator end to end on the simulator's IMU, wheels and ground truth,
// with a front-end stand-in at 10 Hz (a map-based front-end: each keyframe pose is the truth
// with independent noise, the measurement is the increment between two of them): it tracks,
// bounds its window, gates an outlier that pulls static fusion, goes conservative when its
// only exteroceptive sensor drops out and recovers after it, runs without IMU, and refuses
// every kind of bad input without a NaN in the state; with two healthy stand-ins it fuses as
// static fusion does.
#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"
#include "dynamic_fusion_slam/core/fusion/odometry_increment.h"
#include "dynamic_fusion_slam/core/fusion/sliding_window_estimator.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>

using namespace dynamic_fusion_slam::core;

namespace {

struct RunConfig {
  double duration = 8.0;
  bool wheel = true;
  double dropout_start = -1.0, dropout_end = -1.0;  ///< stand-in silent in [start, end)
  /// Stand-in faulty in [start, end): each step 0.3 m too long (a front-end that lost track).
  double fault_start = -1.0, fault_end = -1.0;
  double sigma_p = 0.01, sigma_r = 0.002;           ///< stand-in noise [m, rad]
  /// A second, independent map-based stand-in ("stereo", same noise) when true.
  bool second = false;
};

SlidingWindowOptions optionsFor(const sim::ScenarioOptions& so) {
  SlidingWindowOptions o;
  o.imu.gyro_noise_density = so.imu.gyro_noise_density;
  o.imu.accel_noise_density = so.imu.accel_noise_density;
  o.imu.gyro_random_walk = std::max(so.imu.gyro_bias_walk, 1e-6);
  o.imu.accel_random_walk = std::max(so.imu.accel_bias_walk, 1e-5);
  return o;
}

/// Static fusion of @p sensor alone, without the IMU.
SlidingWindowOptions staticWithoutImu(const sim::ScenarioOptions& so, const std::string& sensor) {
  SlidingWindowOptions o = optionsFor(so);
  o.use_imu = false;
  o.sensors = {sensor};
  o.adaptive = o.adaptive.staticFusion();
  return o;
}

class Sink : public sim::SimSink {
 public:
  Sink(Estimator& e, const sim::Simulator& s, const RunConfig& c)
      : e_(e), R_(s.rig().T_base_imu.linear()), c_(c), rng_(7) {}

  void onImu(const ImuSample& s) override {
    ImuSample b = s;
    b.gyro = R_ * s.gyro;
    b.accel = R_ * s.accel;
    e_.addImu(b, nullptr);
    record(s.t);
  }
  void onWheelOdom(const sim::WheelOdom& w) override {
    if (!c_.wheel) return;
    OdometryReading r;
    r.t = w.stamp;
    r.pose = w.T_odom_base;
    r.covariance = w.pose_covariance;
    if (have_wheel_) e_.addMeasurement(odometryIncrement(last_wheel_, r, "wheel_odom"), nullptr);
    last_wheel_ = r;
    have_wheel_ = true;
  }
  void onGroundTruth(const NavState& s) override {
    gt.push_back({s.t, s.pose});
    if (!started_) {
      composed_ = s.pose;
      last_noisy_ = s.pose;
      last_noisy_second_ = s.pose;
      NavState init = s;
      init.gyro_bias = R_ * s.gyro_bias;
      init.accel_bias = R_ * s.accel_bias;
      e_.setInitialState(init);
      started_ = true;
      last_kf_ = s;
      return;
    }
    if (s.t - last_kf_.t < 0.1 - 1e-6) return;
    const bool silent = s.t >= c_.dropout_start && s.t < c_.dropout_end;
    if (!silent) {
      std::normal_distribution<double> n(0.0, 1.0);
      SensorMeasurement m = standIn("lidar", SensorKind::Lidar, s, &last_noisy_);
      if (s.t >= c_.fault_start && s.t < c_.fault_end) m.pose.translation() += Vec3(0.3, 0, 0);
      e_.addMeasurement(m, nullptr);
      if (c_.second) {
        e_.addMeasurement(standIn("stereo", SensorKind::Stereo, s, &last_noisy_second_), nullptr);
      }
      composed_ = composed_ * m.pose;
      composed_error = (composed_.translation() - s.pose.translation()).norm();
      last_kf_ = s;
    } else {
      last_kf_ = s;  // a real front-end restarts from its last sweep after a dropout
      last_noisy_ = s.pose;
      last_noisy_second_ = s.pose;
    }
  }

  /// The increment from the last keyframe to @p s of a stand-in whose keyframe poses are the
  /// truth with independent noise (@p last_noisy: its previous noisy pose).
  SensorMeasurement standIn(const std::string& id, SensorKind kind, const NavState& s,
                            Pose3* last_noisy) {
    std::normal_distribution<double> n(0.0, 1.0);
    SensorMeasurement m;
    m.sensor_id = id;
    m.kind = kind;
    m.t_start = last_kf_.t;
    m.t_end = s.t;
    Pose3 noisy = s.pose;
    noisy.translation() += Vec3(n(rng_), n(rng_), n(rng_)) * c_.sigma_p;
    noisy.linear() = noisy.linear() * expSO3(Vec3(n(rng_), n(rng_), n(rng_)) * c_.sigma_r);
    m.pose = last_noisy->inverse() * noisy;
    *last_noisy = noisy;
    // The increment's covariance: the errors of both keyframe poses.
    m.covariance = Mat6::Identity() * 2.0 * c_.sigma_p * c_.sigma_p;
    m.covariance.bottomRightCorner<3, 3>() = Mat3::Identity() * 2.0 * c_.sigma_r * c_.sigma_r;
    m.quality.feature_count = 500;
    m.quality.inlier_ratio = 0.9;
    return m;
  }

  /// Estimate against the truth at each IMU stamp with a state.
  void record(double t) {
    if (!e_.hasState() || gt.empty()) return;
    const NavState s = e_.state();
    if (!s.pose.matrix().allFinite()) {
      ++non_finite;
      return;
    }
    if (std::abs(gt.back().t - s.t) > 0.006) return;
    const double err = (s.pose.translation() - gt.back().pose.translation()).norm();
    errors.push_back({t, err});
    const FusionStatus st = e_.status();
    modes.push_back({t, st.mode});
    for (const auto& x : st.sensors) {
      if (x.sensor_id == "lidar") lidar_states.push_back({t, x.state});
      weights[x.sensor_id].push_back(x.weight);
    }
  }

  double maxErrorBetween(double a, double b) const {
    double m = 0.0;
    for (const auto& e : errors)
      if (e.first >= a && e.first < b) m = std::max(m, e.second);
    return m;
  }
  double rmsErrorBetween(double a, double b) const {
    double sum = 0.0;
    int n = 0;
    for (const auto& e : errors) {
      if (e.first < a || e.first >= b) continue;
      sum += e.second * e.second;
      ++n;
    }
    return n > 0 ? std::sqrt(sum / n) : std::numeric_limits<double>::infinity();
  }
  double meanWeight(const std::string& id) const {
    const auto it = weights.find(id);
    if (it == weights.end() || it->second.empty()) return -1.0;
    double sum = 0.0;
    for (double w : it->second) sum += w;
    return sum / it->second.size();
  }
  double errorAt(double t) const {
    for (const auto& e : errors)
      if (e.first >= t) return e.second;
    return errors.empty() ? std::numeric_limits<double>::infinity() : errors.back().second;
  }

  Trajectory gt;
  std::vector<std::pair<double, double>> errors;
  std::vector<std::pair<double, FusionMode>> modes;
  std::vector<std::pair<double, SensorState>> lidar_states;
  std::map<std::string, std::vector<double>> weights;  ///< per sensor, at every recorded stamp
  int non_finite = 0;
  double composed_error = 0.0;  ///< the stand-in's own composition against the truth

 private:
  Pose3 composed_ = Pose3::Identity();
  Pose3 last_noisy_ = Pose3::Identity();
  Pose3 last_noisy_second_ = Pose3::Identity();
  Estimator& e_;
  Mat3 R_;
  RunConfig c_;
  std::mt19937 rng_;
  bool started_ = false;
  NavState last_kf_;
  OdometryReading last_wheel_;
  bool have_wheel_ = false;
};

sim::ScenarioOptions scenario(double duration) {
  sim::ScenarioOptions so =
      sim::loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml");
  so.duration = duration;
  so.camera.enabled = false;
  so.lidar.enabled = false;
  so.faults.clear();
  return so;
}

/// The same run through adaptive and through static fusion.
struct AdaptiveAndStatic {
  explicit AdaptiveAndStatic(const RunConfig& c)
      : so(scenario(c.duration)), sim_adaptive(so), sim_static(so) {
    adaptive = std::make_unique<SlidingWindowEstimator>(optionsFor(so));
    SlidingWindowOptions o = optionsFor(so);
    o.adaptive = o.adaptive.staticFusion();
    fixed = std::make_unique<SlidingWindowEstimator>(o);
    adaptive_sink = std::make_unique<Sink>(*adaptive, sim_adaptive, c);
    static_sink = std::make_unique<Sink>(*fixed, sim_static, c);
    sim_adaptive.run(*adaptive_sink);
    sim_static.run(*static_sink);
  }
  sim::ScenarioOptions so;
  sim::Simulator sim_adaptive, sim_static;
  std::unique_ptr<SlidingWindowEstimator> adaptive, fixed;
  std::unique_ptr<Sink> adaptive_sink, static_sink;
};

}  // namespace

TEST(SlidingWindow, FactoryBuildsIt) {
  EstimatorOptions o;
  o.name = "sliding_window";
  auto e = makeEstimator(o);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->name(), "adaptive_fusion");
  o.sliding_window.adaptive = o.sliding_window.adaptive.staticFusion();
  EXPECT_EQ(makeEstimator(o)->name(), "static_fusion");
  o.sliding_window.node_merge_tolerance = -1.0;
  EXPECT_FALSE(o.validate().empty());
  EXPECT_EQ(makeEstimator(o), nullptr);
}

TEST(SlidingWindow, TracksWithImuWheelsAndRelativePoses) {
  RunConfig c;
  const sim::ScenarioOptions so = scenario(c.duration);
  sim::Simulator simulator(so);
  SlidingWindowEstimator e(optionsFor(so));
  Sink sink(e, simulator, c);
  simulator.run(sink);
  ASSERT_FALSE(sink.errors.empty());
  EXPECT_EQ(sink.non_finite, 0);
  // The stand-in is drift-free with 1 cm keyframe noise; the fusion chains its increments from
  // an anchor on its own (fused) pose (measurement_chain.h): measured 7 cm at most over 8 s.
  EXPECT_LT(sink.maxErrorBetween(0.0, 100.0), 0.12);
  EXPECT_LT(sink.errors.back().second, 0.10);
  EXPECT_LT(sink.composed_error, 0.05);
  EXPECT_LE(e.windowSize(), e.options().adaptive.window_size);
  const FusionStatus st = e.status();
  int fused_sensors = 0;
  for (const auto& s : st.sensors) {
    if (s.sensor_id == "lidar" || s.sensor_id == "wheel_odom") {
      ++fused_sensors;
      EXPECT_GT(s.weight, 0.5) << s.sensor_id;
      EXPECT_GT(s.accepted, 40) << s.sensor_id;
      EXPECT_EQ(s.state, SensorState::Healthy) << s.sensor_id;
    }
  }
  EXPECT_EQ(fused_sensors, 2);
  EXPECT_EQ(st.mode, FusionMode::Normal);
  // Every measurement was solved; the records carry the cost.
  ASSERT_FALSE(e.solveRecords().empty());
  for (const auto& r : e.solveRecords()) EXPECT_GT(r.nodes, 0);
}

TEST(SlidingWindow, HealthySensorsFuseAsStaticFusionDoes) {
  // Nothing wrong: two stand-ins whose noise is what their covariances say (no wheels: the
  // simulator's slip makes them inconsistent, and rightly down-weighted). The adaptive
  // mechanisms must then stay out of the way: the weights near 1 and the error that of static
  // fusion (a healthy sensor's score noise once cost 14-17% of ATE in the corridor).
  RunConfig c;
  c.duration = 12.0;
  c.wheel = false;
  c.second = true;
  AdaptiveAndStatic run(c);
  const Sink& a = *run.adaptive_sink;
  const Sink& s = *run.static_sink;
  const SlidingWindowEstimator& adaptive = *run.adaptive;
  const double ea = a.rmsErrorBetween(1.0, 100.0), es = s.rmsErrorBetween(1.0, 100.0);
  std::printf("healthy: rms error adaptive %.4f m, static %.4f m; mean weight lidar %.3f, stereo %.3f\n",
              ea, es, a.meanWeight("lidar"), a.meanWeight("stereo"));
  EXPECT_EQ(a.non_finite, 0);
  EXPECT_GT(a.meanWeight("lidar"), 0.9);
  EXPECT_GT(a.meanWeight("stereo"), 0.9);
  EXPECT_LT(ea, 1.15 * es + 0.002);
  for (const auto& x : adaptive.status().sensors) {
    if (x.sensor_id == "lidar") {
      EXPECT_EQ(x.state, SensorState::Healthy);
    }
  }
}

TEST(SlidingWindow, FaultyFrontEndIsRejectedWhileStaticFusionIsPulled) {
  RunConfig c;
  c.fault_start = 4.0;
  c.fault_end = 5.0;
  c.wheel = true;
  AdaptiveAndStatic run(c);
  const Sink& a = *run.adaptive_sink;
  const Sink& s = *run.static_sink;
  const SlidingWindowEstimator& adaptive = *run.adaptive;
  const double ea = a.maxErrorBetween(4.0, 6.0);
  const double es = s.maxErrorBetween(4.0, 6.0);
  EXPECT_LT(ea, 0.2);
  EXPECT_GT(es, 2.0 * ea) << "static " << es << " adaptive " << ea;
  std::printf("fault of 0.3 m per step for 1 s: max error static %.3f m, adaptive %.3f m\n", es, ea);
  int gated = 0;
  for (const auto& x : adaptive.status().sensors)
    if (x.sensor_id == "lidar") gated = x.rejected;
  EXPECT_GE(gated, 3);
}

TEST(SlidingWindow, DropoutGoesConservativeAndRecovers) {
  RunConfig c;
  c.duration = 9.0;
  c.wheel = false;
  c.dropout_start = 3.0;
  c.dropout_end = 5.0;
  const sim::ScenarioOptions so = scenario(c.duration);
  sim::Simulator simulator(so);
  SlidingWindowEstimator e(optionsFor(so));
  Sink sink(e, simulator, c);
  simulator.run(sink);
  EXPECT_EQ(sink.non_finite, 0);
  bool conservative_in_gap = false, failed_in_gap = false;
  for (const auto& m : sink.modes)
    if (m.first > 3.7 && m.first < 5.0 && m.second == FusionMode::Conservative) conservative_in_gap = true;
  for (const auto& s : sink.lidar_states)
    if (s.first > 3.7 && s.first < 5.0 && s.second == SensorState::Failed) failed_in_gap = true;
  EXPECT_TRUE(conservative_in_gap);
  EXPECT_TRUE(failed_in_gap);
  // Back to normal and healthy within 40 frames (4 s at 10 Hz) of the sensor's return; in
  // fact within recovery_frames plus a few.
  double back_normal = -1.0;
  for (const auto& s : sink.lidar_states) {
    if (s.first > 5.0 && s.second == SensorState::Healthy) {
      back_normal = s.first;
      break;
    }
  }
  ASSERT_GT(back_normal, 0.0);
  EXPECT_LT(back_normal - 5.0, 1.5);
  EXPECT_EQ(sink.modes.back().second, FusionMode::Normal);
  // The conservative propagation keeps the drift bounded and the re-anchoring brings it back.
  EXPECT_LT(sink.maxErrorBetween(3.0, 5.0), 1.5);
  EXPECT_LT(sink.errorAt(8.5), sink.maxErrorBetween(4.9, 5.1) + 0.05);
}

TEST(SlidingWindow, RunsWithoutImuOnRelativePosesAlone) {
  RunConfig c;
  c.wheel = false;
  const sim::ScenarioOptions so = scenario(c.duration);
  sim::Simulator simulator(so);
  SlidingWindowEstimator e(staticWithoutImu(so, "lidar"));
  Sink sink(e, simulator, c);
  simulator.run(sink);
  ASSERT_TRUE(e.hasState());
  EXPECT_EQ(sink.non_finite, 0);
  // 80 steps of 1 cm noise: a random walk of ~0.1 m, plus the rotation noise's lever arm.
  const NavState s = e.state();
  const Vec3 err = s.pose.translation() - sink.gt.back().pose.translation();
  EXPECT_LT(err.norm(), 0.35);
}

TEST(SlidingWindow, OdometryCovarianceScaleWidensWhatTheWheelsAloneTell) {
  // Wheels alone, no IMU: the position's variance is the composed increments', scaled.
  const auto positionVariance = [](double scale) {
    RunConfig c;
    const sim::ScenarioOptions so = scenario(c.duration);
    sim::Simulator simulator(so);
    SlidingWindowOptions o = staticWithoutImu(so, "wheel_odom");
    o.odometry_covariance_scale = scale;
    EXPECT_TRUE(o.validate().empty()) << o.validate();
    SlidingWindowEstimator e(o);
    Sink sink(e, simulator, c);
    simulator.run(sink);
    EXPECT_TRUE(e.hasState());
    EXPECT_EQ(sink.non_finite, 0);
    return e.poseCovariance().topLeftCorner<3, 3>().trace();
  };
  const double nominal = positionVariance(1.0);
  const double wide = positionVariance(4.0);
  ASSERT_GT(nominal, 0.0);
  // Less than 4: the motion model's prior between the nodes is not scaled (measured 2.86).
  EXPECT_GT(wide / nominal, 2.5);
  EXPECT_LT(wide / nominal, 4.0);
  SlidingWindowOptions bad;
  for (double v : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    bad.odometry_covariance_scale = v;
    EXPECT_NE(bad.validate().find("odometry_covariance_scale"), std::string::npos) << v;
  }
}

TEST(SlidingWindow, BadInputNeverCorruptsTheState) {
  const sim::ScenarioOptions so = scenario(1.0);
  SlidingWindowEstimator e(optionsFor(so));
  NavState init;
  init.t = 0.0;
  e.setInitialState(init);
  std::string why;
  // IMU at rest for 0.5 s.
  for (int k = 0; k <= 100; ++k) {
    ImuSample s;
    s.t = 0.005 * k;
    s.accel = Vec3(0, 0, kGravity);
    ASSERT_TRUE(e.addImu(s, &why)) << why;
  }
  ImuSample nan;
  nan.t = 0.6;
  nan.gyro = Vec3(std::nan(""), 0, 0);
  EXPECT_FALSE(e.addImu(nan, &why));
  ImuSample old;
  old.t = 0.1;
  EXPECT_FALSE(e.addImu(old, &why));
  ImuSample absurd;
  absurd.t = 0.61;
  absurd.accel = Vec3(1e4, 0, 0);
  EXPECT_FALSE(e.addImu(absurd, &why));

  SensorMeasurement m;
  m.sensor_id = "lidar";
  m.kind = SensorKind::Lidar;
  m.t_start = 0.2;
  m.t_end = 0.3;
  m.covariance = Mat6::Identity() * 1e-4;
  EXPECT_TRUE(e.addMeasurement(m, &why)) << why;
  SensorMeasurement bad = m;
  bad.t_start = 0.3;
  bad.t_end = 0.4;
  bad.covariance(0, 0) = std::nan("");
  EXPECT_FALSE(e.addMeasurement(bad, &why));
  bad.covariance = Mat6::Identity() * -1.0;  // not positive definite
  EXPECT_FALSE(e.addMeasurement(bad, &why));
  bad.covariance = Mat6::Identity() * 1e-4;
  bad.pose.translation() = Vec3(std::numeric_limits<double>::infinity(), 0, 0);
  EXPECT_FALSE(e.addMeasurement(bad, &why));
  SensorMeasurement dup = m;  // same stamp again
  EXPECT_FALSE(e.addMeasurement(dup, &why));
  SensorMeasurement backwards = m;
  backwards.t_start = 0.25;
  backwards.t_end = 0.2;
  EXPECT_FALSE(e.addMeasurement(backwards, &why));
  // From far before the window: refused with a reason, no crash.
  SensorMeasurement ancient = m;
  ancient.sensor_id = "stereo";
  ancient.t_start = -100.0;
  ancient.t_end = 0.45;
  EXPECT_FALSE(e.addMeasurement(ancient, &why));
  EXPECT_FALSE(why.empty());
  // From the future of the IMU: refused.
  SensorMeasurement future = m;
  future.sensor_id = "future";
  future.t_start = 0.4;
  future.t_end = 50.0;
  EXPECT_FALSE(e.addMeasurement(future, &why));
  // Slightly ahead of the IMU: waits for it, then is fused.
  SensorMeasurement ahead = m;
  ahead.t_start = 0.3;
  ahead.t_end = 0.65;
  EXPECT_TRUE(e.addMeasurement(ahead, &why)) << why;
  for (int k = 0; k < 20; ++k) {
    ImuSample s;
    s.t = 0.62 + 0.005 * k;
    s.accel = Vec3(0, 0, kGravity);
    e.addImu(s, &why);
  }
  const NavState s = e.state();
  EXPECT_TRUE(s.pose.matrix().allFinite());
  EXPECT_TRUE(s.velocity.allFinite());
  EXPECT_LT(s.pose.translation().norm(), 0.05);  // at rest it stays put
  EXPECT_TRUE(e.poseCovariance().allFinite());
}
