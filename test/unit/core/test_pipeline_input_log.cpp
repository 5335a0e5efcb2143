// The recorded input log: what is saved reads back bit for bit (including the "not available"
// NaN figures), and broken files are refused with the line that failed. A replay records the
// estimator's position covariance with every trajectory stamp (the bench's consistency figures).
#include "dynamic_fusion_slam/core/pipeline/input_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>
#include <unistd.h>

using namespace dynamic_fusion_slam::core;

namespace {

std::string tempPath(const char* tag) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/dfs_input_log_" + tag + "_" +
         std::to_string(::getpid()) + ".txt";
}

InputLog sampleLog() {
  InputLog log;
  RecordedInput imu;
  imu.sample.t = 100.005;
  imu.sample.gyro = Vec3(0.01, -0.02, 0.3);
  imu.sample.accel = Vec3(0.1, 0.2, 9.81);
  log.inputs.push_back(imu);
  RecordedInput m;
  m.imu = false;
  m.measurement.sensor_id = "lidar";
  m.measurement.kind = SensorKind::Lidar;
  m.measurement.t_start = 100.0;
  m.measurement.t_end = 100.1;
  m.measurement.valid = false;
  m.measurement.pose = Eigen::Translation3d(0.1, 0.0, 0.02) *
                       Eigen::AngleAxisd(0.05, Vec3(0.0, 0.6, 0.8));
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) m.measurement.covariance(r, c) = (r == c ? 1e-4 : 1e-7 * (r + c));
  m.measurement.quality.feature_count = 812;
  m.measurement.quality.residual_rms = NAN;
  m.measurement.quality.hessian_eigenvalues = {{1, 2, 3, 4, 5, 6.5}};
  m.measurement.quality.degenerate_direction = Vec3(1, 0, 0);
  m.measurement.quality.frozen = true;
  m.measurement.quality.dropout_count = 3;
  m.measurement.quality.saturated_share = 0.21;
  log.inputs.push_back(m);
  StampedPose p;
  p.t = 100.0;
  p.pose = m.measurement.pose;
  log.ground_truth.push_back(p);
  NavState s;
  s.t = 100.0;
  s.velocity = Vec3(1, 2, 3);
  s.accel_bias = Vec3(0.05, -0.03, 0.04);
  log.ground_truth_states.push_back(s);
  return log;
}

/// Its state advances with every IMU sample; its position variance is the sample's stamp.
class ClockEstimator : public Estimator {
 public:
  void setInitialState(const NavState& s) override { state_ = s; }
  bool addImu(const ImuSample& s, std::string*) override {
    state_.t = s.t;
    return true;
  }
  bool addMeasurement(const SensorMeasurement&, std::string*) override { return false; }
  bool hasState() const override { return true; }
  NavState state() const override { return state_; }
  Mat6 poseCovariance() const override { return Mat6::Identity() * state_.t; }
  FusionStatus status() const override { return FusionStatus(); }
  std::string name() const override { return "clock"; }

 private:
  NavState state_;
};

}  // namespace

TEST(Replay, RecordsTheCovarianceAtEveryTrajectoryStamp) {
  std::vector<RecordedInput> inputs;
  for (int k = 1; k <= 10; ++k) {
    RecordedInput in;
    in.sample.t = 0.02 * k;
    inputs.push_back(in);
  }
  RecordedInput m;
  m.imu = false;
  m.measurement.t_start = 0.1;
  inputs.push_back(m);
  ClockEstimator est;
  const ReplayResult r = replayInputs(inputs, est, nullptr, 0.05);
  EXPECT_EQ(r.refused, 1);
  ASSERT_EQ(r.trajectory.size(), 4u);  // 0.02, 0.08, 0.14, 0.20 with the 0.05 s period
  ASSERT_EQ(r.covariances.size(), r.trajectory.size());
  for (std::size_t k = 0; k < r.trajectory.size(); ++k) {
    EXPECT_DOUBLE_EQ(r.covariances[k].t, r.trajectory[k].t);
    EXPECT_TRUE(r.covariances[k].covariance.isApprox(Mat3::Identity() * r.trajectory[k].t));
  }
}

TEST(InputLog, RoundTripIsExact) {
  const InputLog in = sampleLog();
  const std::string path = tempPath("roundtrip");
  std::string err;
  ASSERT_TRUE(saveInputLog(path, in, &err)) << err;
  InputLog out;
  ASSERT_TRUE(loadInputLog(path, &out, &err)) << err;
  std::remove(path.c_str());
  ASSERT_EQ(out.inputs.size(), 2u);
  EXPECT_TRUE(out.inputs[0].imu);
  EXPECT_EQ(out.inputs[0].sample.t, 100.005);
  EXPECT_EQ(out.inputs[0].sample.accel, in.inputs[0].sample.accel);
  const SensorMeasurement& a = in.inputs[1].measurement;
  const SensorMeasurement& b = out.inputs[1].measurement;
  EXPECT_FALSE(out.inputs[1].imu);
  EXPECT_EQ(b.sensor_id, "lidar");
  EXPECT_EQ(b.kind, SensorKind::Lidar);
  EXPECT_EQ(b.t_end, 100.1);
  EXPECT_FALSE(b.valid);
  EXPECT_FALSE(b.absolute);
  EXPECT_LT((b.pose.matrix() - a.pose.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(b.covariance, a.covariance);
  EXPECT_EQ(b.quality.feature_count, 812);
  EXPECT_TRUE(std::isnan(b.quality.residual_rms));
  EXPECT_EQ(b.quality.hessian_eigenvalues[5], 6.5);
  EXPECT_EQ(b.quality.degenerate_direction, Vec3(1, 0, 0));
  EXPECT_TRUE(b.quality.frozen);
  EXPECT_EQ(b.quality.dropout_count, 3);
  EXPECT_EQ(b.quality.saturated_share, 0.21);
  ASSERT_EQ(out.ground_truth.size(), 1u);
  ASSERT_EQ(out.ground_truth_states.size(), 1u);
  EXPECT_EQ(out.ground_truth_states[0].velocity, Vec3(1, 2, 3));
  EXPECT_EQ(out.ground_truth_states[0].accel_bias, in.ground_truth_states[0].accel_bias);
}

TEST(InputLog, ReadsLogsWrittenBeforeSaturatedShare) {
  // Write the current format, then cut the last field (saturated_share) off the M record:
  // that is the line an older build wrote.
  const std::string path = tempPath("old_format");
  std::string err;
  ASSERT_TRUE(saveInputLog(path, sampleLog(), &err)) << err;
  std::vector<std::string> lines;
  {
    std::ifstream is(path);
    for (std::string line; std::getline(is, line);) lines.push_back(line);
  }
  bool cut = false;
  for (std::string& line : lines) {
    if (line.rfind("M ", 0) != 0) continue;
    line = line.substr(0, line.find_last_of(' '));
    cut = true;
  }
  ASSERT_TRUE(cut);
  {
    std::ofstream os(path);
    for (const std::string& line : lines) os << line << '\n';
  }
  InputLog out;
  ASSERT_TRUE(loadInputLog(path, &out, &err)) << err;
  ASSERT_EQ(out.inputs.size(), 2u);
  EXPECT_EQ(out.inputs[1].measurement.quality.dropout_count, 3);
  EXPECT_EQ(out.inputs[1].measurement.quality.saturated_share, -1.0);  // n/a
  // A malformed trailing field is still refused.
  {
    std::ofstream os(path);
    for (const std::string& line : lines) os << line << (line.rfind("M ", 0) == 0 ? " x" : "") << '\n';
  }
  EXPECT_FALSE(loadInputLog(path, &out, &err));
  std::remove(path.c_str());
}

TEST(InputLog, RefusesBrokenFiles) {
  InputLog out;
  std::string err;
  EXPECT_FALSE(loadInputLog("/nonexistent/dfs.log", &out, &err));
  EXPECT_NE(err.find("cannot read"), std::string::npos);

  const std::string path = tempPath("broken");
  {
    std::ofstream os(path);
    os << "something else\n";
  }
  EXPECT_FALSE(loadInputLog(path, &out, &err));
  EXPECT_NE(err.find("not a dfs_input_log"), std::string::npos);
  {
    std::ofstream os(path);
    os << "dfs_input_log 1\nI 1.0 0 0 0 0 0 9.8\nI 1.005 0 0 x 0 0 9.8\n";
  }
  EXPECT_FALSE(loadInputLog(path, &out, &err));
  EXPECT_NE(err.find(":3:"), std::string::npos) << err;
  {
    std::ofstream os(path);
    os << "dfs_input_log 1\nI nan 0 0 0 0 0 9.8\n";
  }
  EXPECT_FALSE(loadInputLog(path, &out, &err)) << "a NaN stamp must be refused";
  std::remove(path.c_str());

  InputLog bad = sampleLog();
  bad.inputs[1].measurement.sensor_id = "two words";
  EXPECT_FALSE(saveInputLog(path, bad, &err));
}
