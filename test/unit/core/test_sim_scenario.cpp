// Scenario loading/validation, determinism of the whole stream, event order, world facts.
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;

namespace {

std::string scenarioPath(const std::string& name) { return std::string(DFS_SOURCE_DIR) + "/scenarios/" + name + ".yaml"; }

/// Small and fast version of a scenario.
ScenarioOptions small(const std::string& name, double duration = 3.0) {
  ScenarioOptions s = loadScenario(scenarioPath(name));
  s.duration = duration;
  s.camera.width = 160;
  s.camera.height = 120;
  s.camera.fx = s.camera.fy = 100.0;
  s.camera.cx = s.camera.cy = -1.0;
  s.lidar.columns = 360;
  return s;
}

/// Records everything, with the order of arrival.
struct RecordingSink : SimSink {
  std::vector<ImuSample> imu;
  std::vector<LidarScan> lidar;
  std::vector<StereoFrame> stereo;
  std::vector<WheelOdom> wheel;
  std::vector<NavState> gt;
  std::vector<double> arrival;  ///< availability time of each message in order
  void onImu(const ImuSample& m) override { imu.push_back(m); arrival.push_back(m.t); }
  void onLidar(const LidarScan& s) override { lidar.push_back(s); arrival.push_back(s.stamp + s.sweep_duration); }
  void onStereo(const StereoFrame& f) override {
    StereoFrame c{f.stamp, f.left.clone(), f.right.clone(), cv::Mat()};
    stereo.push_back(c);
    arrival.push_back(f.stamp);
  }
  void onWheelOdom(const WheelOdom& w) override { wheel.push_back(w); arrival.push_back(w.stamp); }
  void onGroundTruth(const NavState& n) override { gt.push_back(n); arrival.push_back(n.t); }
};

void expectThrowsWith(const std::string& yaml, const std::string& needle) {
  try {
    parseScenario(yaml);
    ADD_FAILURE() << "no exception for: " << yaml;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "message: " << e.what();
  }
}

}  // namespace

TEST(SimScenario, AllShippedScenariosLoadAndValidate) {
  for (const char* n : {"indoor_hall", "outdoor_park", "corridor", "indoor_hall_faults", "outdoor_park_faults",
                        "corridor_faults"}) {
    ScenarioOptions s;
    ASSERT_NO_THROW(s = loadScenario(scenarioPath(n))) << n;
    EXPECT_EQ(s.validate(), "") << n;
    EXPECT_EQ(s.name, n);
    EXPECT_DOUBLE_EQ(s.duration, 60.0);
  }
  const ScenarioOptions hall = loadScenario(scenarioPath("indoor_hall"));
  EXPECT_EQ(hall.seed, 11u);
  EXPECT_EQ(hall.world.type, WorldType::IndoorHall);
  EXPECT_EQ(hall.lidar.rings, 16);
  EXPECT_DOUBLE_EQ(hall.imu.rate, 200.0);
  EXPECT_DOUBLE_EQ(hall.camera.baseline, 0.12);
  // Optical frame: camera z (forward) is base x, camera x (right) is base -y.
  const Mat3 R = hall.extrinsics.T_base_camera.linear();
  EXPECT_LT((R.col(2) - Vec3::UnitX()).norm(), 1e-9);
  EXPECT_LT((R.col(0) + Vec3::UnitY()).norm(), 1e-9);
  EXPECT_LT((R.col(1) + Vec3::UnitZ()).norm(), 1e-9);
  const ScenarioOptions faults = loadScenario(scenarioPath("indoor_hall_faults"));
  EXPECT_GE(faults.faults.size(), 8u);
  EXPECT_EQ(loadScenario(scenarioPath("outdoor_park")).trajectory.profile, TrajectoryProfile::Handheld);
}

TEST(SimScenario, LoaderRejectsBadValuesWithClearMessages) {
  expectThrowsWith("imu: {rate: -5}", "imu.rate");
  expectThrowsWith("lidar: {rings: 0}", "lidar.rings");
  expectThrowsWith("lidar: {min_range: 10, max_range: 5}", "lidar ranges");
  expectThrowsWith("duration: .nan", "duration");
  expectThrowsWith("duration: abc", "duration");
  expectThrowsWith("world: {type: moon}", "moon");
  expectThrowsWith("camera: {mode: thermal}", "thermal");
  expectThrowsWith("camera: {widht: 320}", "unknown key 'widht'");
  expectThrowsWith("colour: red", "unknown key 'colour'");
  expectThrowsWith("trajectory: {profile: flying}", "flying");
  expectThrowsWith("faults: [{kind: dropout, sensor: lidar, start: 5, end: 2}]", "start < end");
  expectThrowsWith("faults: [{kind: meteor, sensor: lidar, start: 1, end: 2}]", "meteor");
  expectThrowsWith("faults: [{kind: fog, sensor: camera, start: 1, end: 2, magnitude: 5}]", "applies to lidar");
  expectThrowsWith("faults: [{kind: darkness, sensor: camera, start: 1, end: 2, magnitude: 3}]", "(0,1)");
  expectThrowsWith("faults: [{kind: dropout, sensor: sonar, start: 1, end: 2}]", "sonar");
  expectThrowsWith("extrinsics: {imu: {xyz: [1, 2]}}", "3 numbers");
  expectThrowsWith("imu: [1, 2]", "expected a map");
  expectThrowsWith("[1, 2, 3]", "top level");
  expectThrowsWith("imu: {rate: [", "YAML");
  EXPECT_THROW(loadScenario("/nonexistent/scenario.yaml"), std::runtime_error);
  // An empty map is valid: every key has a default.
  EXPECT_NO_THROW(parseScenario("{}"));
  // The Simulator validates too.
  ScenarioOptions bad;
  bad.camera.rate = 0.0;
  EXPECT_THROW(Simulator s(bad), std::runtime_error);
}

TEST(SimScenario, SameSeedGivesIdenticalStreamDifferentSeedDiffers) {
  RecordingSink a, b, c;
  {
    Simulator s(small("indoor_hall", 1.0));
    s.run(a);
  }
  {
    Simulator s(small("indoor_hall", 1.0));
    s.run(b);
  }
  {
    ScenarioOptions o = small("indoor_hall", 1.0);
    o.seed = 12345;
    Simulator s(o);
    s.run(c);
  }
  ASSERT_EQ(a.imu.size(), b.imu.size());
  ASSERT_EQ(a.lidar.size(), b.lidar.size());
  ASSERT_EQ(a.stereo.size(), b.stereo.size());
  for (std::size_t k = 0; k < a.imu.size(); ++k) {
    EXPECT_EQ(a.imu[k].accel, b.imu[k].accel);
    EXPECT_EQ(a.imu[k].gyro, b.imu[k].gyro);
  }
  for (std::size_t k = 0; k < a.lidar.size(); ++k) {
    ASSERT_EQ(a.lidar[k].points.size(), b.lidar[k].points.size());
    for (std::size_t i = 0; i < a.lidar[k].points.size(); ++i) ASSERT_EQ(a.lidar[k].points[i].x, b.lidar[k].points[i].x);
  }
  for (std::size_t k = 0; k < a.stereo.size(); ++k) EXPECT_EQ(cv::norm(a.stereo[k].left, b.stereo[k].left, cv::NORM_INF), 0.0);
  for (std::size_t k = 0; k < a.gt.size(); ++k) EXPECT_TRUE(a.gt[k].pose.isApprox(b.gt[k].pose, 0.0));
  ASSERT_EQ(a.imu.size(), c.imu.size());
  EXPECT_NE(a.imu[10].accel, c.imu[10].accel);
  EXPECT_FALSE(a.gt[50].pose.isApprox(c.gt[50].pose, 1e-6));
}

TEST(SimScenario, StreamIsInAvailabilityOrderWithConfiguredRates) {
  RecordingSink r;
  Simulator sim(small("indoor_hall", 2.0));
  const SimStats st = sim.run(r);
  for (std::size_t k = 1; k < r.arrival.size(); ++k) ASSERT_LE(r.arrival[k - 1], r.arrival[k] + 1e-12) << k;
  EXPECT_EQ(r.imu.size(), 401u);     // 0, 1/200, ..., 2.0
  EXPECT_EQ(r.gt.size(), 201u);
  EXPECT_EQ(r.wheel.size(), 101u);
  EXPECT_EQ(r.stereo.size(), 41u);
  EXPECT_EQ(r.lidar.size(), 20u);    // sweeps starting 0.0 .. 1.9 (complete before 2.0)
  EXPECT_EQ(st.imu, r.imu.size());
  EXPECT_NEAR(r.imu[1].t - r.imu[0].t, 0.005, 1e-12);
  EXPECT_NEAR(r.lidar[1].stamp - r.lidar[0].stamp, 0.1, 1e-12);
  // Ground truth agrees with the trajectory.
  EXPECT_TRUE(r.gt[37].pose.isApprox(sim.trajectory().pose(0.37), 1e-12));
  // The IMU bias in the ground truth starts at the scenario's initial bias.
  EXPECT_LT((r.gt[0].accel_bias - Vec3(0.05, -0.03, 0.04)).norm(), 1e-3);
}

TEST(SimScenario, WorldsKeepThePathClearAndCorridorIsDegenerateAlongX) {
  for (const char* n : {"indoor_hall", "outdoor_park", "corridor"}) {
    Simulator sim(small(n, 60.0));
    const World& w = sim.world();
    EXPECT_FALSE(w.primitives().empty()) << n;
    // No static primitive within 0.5 m of any base position along the path.
    for (double t = 0.0; t < 60.0; t += 0.5) {
      const Vec3 p = sim.trajectory().pose(t).translation();
      for (int dir = 0; dir < 6; ++dir) {
        Ray r;
        r.o = p + Vec3(0, 0, 0.4);
        r.d = Vec3::Zero();
        r.d[dir / 2] = dir % 2 ? 1.0 : -1.0;
        Hit h;
        if (w.raycast(r, 0.0, 100.0, t, h)) {
          EXPECT_GT(h.t, 0.1) << n << " t=" << t;
        }
      }
    }
  }
  Simulator corr(small("corridor", 60.0));
  EXPECT_LT((corr.world().degenerateAxis() - Vec3::UnitX()).norm(), 1e-12);
  // The robot drives along +x, and the walls run along x beyond LiDAR range in both directions.
  const Vec3 a = corr.trajectory().pose(0).translation(), b = corr.trajectory().pose(60).translation();
  EXPECT_GT((b - a).x(), 50.0);
  EXPECT_LT(std::abs((b - a).y()), 1.0);
  const LidarScan s = corr.lidarScan(10.0);
  for (const LidarPoint& p : s.points) EXPECT_LT(std::hypot(p.x, p.y, p.z), 100.0 + 0.2);
  double max_abs_y = 0;
  for (const LidarPoint& p : s.points) max_abs_y = std::max(max_abs_y, std::abs(static_cast<double>(p.y)));
  EXPECT_LT(max_abs_y, 3.5);  // walls 1.5 m either side of the path
}

TEST(SimScenario, LoopWorldDoesNotDependOnDuration) {
  Simulator a(small("outdoor_park", 1.0)), b(small("outdoor_park", 30.0));
  EXPECT_EQ(a.world().description(), b.world().description());
  ASSERT_EQ(a.world().primitives().size(), b.world().primitives().size());
  for (std::size_t k = 0; k < a.world().primitives().size(); k += 7)
    EXPECT_EQ(a.world().primitives()[k].p0, b.world().primitives()[k].p0);
}

// A run of a scenario with its faults removed (bench_fusion's control) must see the same world:
// the crowd fault's people are drawn last, so nothing else depends on them.
TEST(SimScenario, WithoutItsFaultsTheWorldLacksOnlyTheCrowd) {
  for (const char* name : {"indoor_hall_faults", "outdoor_park_faults"}) {
    SCOPED_TRACE(name);
    const ScenarioOptions with = small(name);
    ScenarioOptions without = with;
    without.faults.clear();
    Simulator a(with), b(without);
    const World &wa = a.world(), &wb = b.world();
    ASSERT_EQ(wa.primitives().size(), wb.primitives().size());
    for (std::size_t k = 0; k < wa.primitives().size(); ++k) EXPECT_EQ(wa.primitives()[k].p0, wb.primitives()[k].p0);
    ASSERT_EQ(wa.lighting().lights.size(), wb.lighting().lights.size());
    for (std::size_t k = 0; k < wa.lighting().lights.size(); ++k) {
      EXPECT_EQ(wa.lighting().lights[k].position, wb.lighting().lights[k].position);
      EXPECT_EQ(wa.lighting().lights[k].intensity, wb.lighting().lights[k].intensity);
    }
    // The same movers first, then the crowd.
    ASSERT_GT(wa.movingObjects().size(), wb.movingObjects().size());
    for (std::size_t k = 0; k < wb.movingObjects().size(); ++k) {
      EXPECT_EQ(wa.movingObjects()[k].a, wb.movingObjects()[k].a);
      EXPECT_EQ(wa.movingObjects()[k].phase, wb.movingObjects()[k].phase);
    }
  }
}
