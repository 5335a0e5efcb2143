// Covariance honesty of the stereo front-end on the simulator (no faults, LiDAR and wheels off)
// like test_lidar_sim_consistency.cpp does for LiDAR: every valid relative measurement
// T_{body(t_start)}_{body(t_end)} is compared with the exact simulated truth
// (SimTrajectory::pose of base_link): error E = Z^-1 T_true as (translation, rotation vector)
// in the body frame at t_end, the right perturbation the covariance is stated in (types.h).
// Printed: median and RMS error, the stated sigma, NEES per dof of the stated covariance (mean,
// median, per axis; the steps that start at a keyframe and the others) and of the motion
// estimate's own covariance (the variance scales of VisualOdometryOptions undone).
// indoor_hall calibrates VisualOdometryOptions::covariance_scale_translation / _rotation; corridor
// (another world: long walls with posters) checks it on data it was not fitted to. Also printed:
// the keyframe count and reasons, landmarks per keyframe, the composed steps' drift and the
// per-step mean rotation error (a bias) with its standard error (steps taken as independent).
//
// Drift (measured with this stream run for 20 s, composed steps against the truth):
// before the stereo matcher's fix (ZNCC at the feature's rounded pixel, +-1 row, parabola
// sub-pixel, point shifted by half the row offset): indoor_hall 0.59 % / 0.35 deg over 19 m
// with 41 keyframes; corridor 0.51 % / 1.55 deg over 20 m with 233 keyframes (~46 landmarks
// against min_landmarks 40), per-step mean roll / pitch error -0.0024 / +0.0025 deg
// (indoor_hall -0.0005 / -0.0001). After it (same row, slanted Lucas-Kanade at the sub-pixel
// feature; test_visual_stereo_depth_bias): indoor_hall 0.34 % / 0.27 deg (roll / pitch
// -0.0004 / +0.0000, standard error 0.0002 / 0.0005); corridor 0.92 % / 0.76 deg with 251
// keyframes (-0.0013 / +0.0011, standard error 0.0012 / 0.0013). That seed is lucky: with
// scenario seeds 101 / 202 corridor drifts 2.46 % / 1.72 deg and 1.91 % / 2.18 deg after the fix
// (1.57 % / 1.73 deg and 2.01 % / 1.94 deg with row_search_px 1 and the parabola), its
// per-step pitch error +0.0045 / +0.0045 deg (+0.0037 / +0.0042 before; standard error
// 0.0011-0.0013), and still +0.0026 / +0.0042 with the exact rendered depth for the
// landmarks: the pitch bias that remains does not come from the stereo depth (the tracker or
// the motion estimate, not investigated yet). The 10 s runs of these tests: indoor_hall
// 0.42 % / 0.37 deg -> 0.72 % / 0.45 deg, corridor 0.20 % / 1.13 deg -> 0.86 % / 0.58 deg: the
// corridor's translation drift got worse.
// With the exact rendered depth for the landmarks the old matcher accepted, corridor drifted
// 0.50 % / 0.59 deg (roll / pitch -0.0011 / +0.0004): what perfect stereo depth would give;
// dropping only the matches off by more than 1 px (40 % of the shiny floor's) left too few
// landmarks (35 per keyframe) and drifted 1.8 % / 0.9-1.2 deg. Earlier block-size figures (old
// matcher): 7 px 3.0 deg with the roll sign flipped, 15 px 2.1 deg, 11 px best.
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/pipeline/sim_visual.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "test_step_error.h"
#include "test_stereo_scenario.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;
namespace v = dynamic_fusion_slam::core::visual;

namespace {

struct Step {
  SensorMeasurement m;
  bool from_keyframe = false;  ///< the step starts at the keyframe it is registered against
};

class StepSink : public SimSink {
 public:
  explicit StepSink(v::VisualOdometry& vo) : vo_(vo) {}
  void onStereo(const StereoFrame& f) override {
    const v::VisualOdometryResult r = vo_.processStereo(f.stamp, f.left, f.right);
    ++frames;
    keyframes += r.keyframe ? 1 : 0;
    if (r.keyframe) ++reasons[r.keyframe_reason];
    if (r.keyframe) {
      landmarks += r.landmark_count;
      depth += r.median_depth_m;
    }
    tracked += r.measurement.quality.tracked_count;
    if (r.measurement.valid) steps.push_back({r.measurement, previous_keyframe_});
    previous_keyframe_ = r.keyframe;
  }
  int frames = 0, keyframes = 0;
  double landmarks = 0, depth = 0, tracked = 0;  ///< sums (keyframes; every frame)
  std::map<std::string, int> reasons;            ///< keyframe reasons
  std::vector<Step> steps;

 private:
  v::VisualOdometry& vo_;
  bool previous_keyframe_ = false;
};

using dynamic_fusion_slam::test::median;
using dynamic_fusion_slam::test::stepError;

struct Consistency {
  int n = 0, frames = 0, keyframes = 0;
  double dist = 0, drift_pct = 0, drift_deg = 0;  ///< composed steps against the truth
  double median_trans = 0, rms_trans = 0, rms_rot_deg = 0, stated_sigma = 0, stated_rot_deg = 0;
  double nees = 0, nees_median = 0, nees_raw = 0, nees_raw_median = 0;
  double nees_kf = 0, nees_other = 0;  ///< mean NEES/dof of steps from / not from a keyframe
  int n_kf = 0;
  Vec6 nees_axis = Vec6::Zero();
  Vec6 mean_error = Vec6::Zero();  ///< per-step mean error (m, rad), body frame: a bias
  Vec6 mean_error_se = Vec6::Zero();  ///< its standard error (independent steps assumed)
};

Consistency run(const std::string& scenario, double duration, const v::VisualOdometryOptions& vopt) {
  Simulator simulator(dynamic_fusion_slam::test::stereoOnlyScenario(scenario, duration));
  std::string why;
  auto vo = makeSimVisualOdometry(simulator.rig(), false, vopt, &why);
  EXPECT_TRUE(vo) << why;
  Consistency c;
  if (!vo) return c;
  StepSink sink(*vo);
  simulator.run(sink);
  c.frames = sink.frames;
  std::printf("%s: keyframes %d: mean %.0f landmarks, median depth %.2f m; %.0f tracked per frame; reasons:",
              scenario.c_str(), sink.keyframes, sink.landmarks / std::max(1, sink.keyframes),
              sink.depth / std::max(1, sink.keyframes), sink.tracked / std::max(1, sink.frames));
  for (const auto& kv : sink.reasons) std::printf(" [%s] %d", kv.first.c_str(), kv.second);
  std::printf("\n");
  c.keyframes = sink.keyframes;
  c.n = static_cast<int>(sink.steps.size());
  if (c.n == 0) return c;
  Vec6 k;
  k << vopt.covariance_scale_translation, vopt.covariance_scale_translation,
      vopt.covariance_scale_translation, vopt.covariance_scale_rotation,
      vopt.covariance_scale_rotation, vopt.covariance_scale_rotation;
  const Vec6 ki = k.cwiseSqrt().cwiseInverse();
  Pose3 composed = Pose3::Identity();
  for (const Step& s : sink.steps) composed = composed * s.m.pose;
  const Pose3 truth_all = simulator.trajectory().pose(sink.steps.front().m.t_start).inverse() *
                          simulator.trajectory().pose(sink.steps.back().m.t_end);
  c.dist = truth_all.translation().norm();
  c.drift_pct = 100.0 * (composed.translation() - truth_all.translation()).norm() / std::max(c.dist, 1e-9);
  c.drift_deg = logSO3(composed.linear().transpose() * truth_all.linear()).norm() * 180.0 / M_PI;
  std::vector<double> et, nees, nees_raw;
  double sq_t = 0, sq_r = 0, st = 0, sr = 0, kf = 0, other = 0;
  for (const Step& s : sink.steps) {
    const SensorMeasurement& m = s.m;
    const Pose3 truth =
        simulator.trajectory().pose(m.t_start).inverse() * simulator.trajectory().pose(m.t_end);
    const Vec6 e = stepError(m.pose, truth);
    et.push_back(e.head<3>().norm());
    sq_t += e.head<3>().squaredNorm();
    sq_r += e.tail<3>().squaredNorm();
    st += m.covariance.topLeftCorner<3, 3>().trace();
    sr += m.covariance.bottomRightCorner<3, 3>().trace();
    const double n6 = e.dot(m.covariance.ldlt().solve(e)) / 6.0;
    nees.push_back(n6);
    (s.from_keyframe ? kf : other) += n6;
    c.n_kf += s.from_keyframe ? 1 : 0;
    const Mat6 raw = ki.asDiagonal() * m.covariance * ki.asDiagonal();
    nees_raw.push_back(e.dot(raw.ldlt().solve(e)) / 6.0);
    for (int i = 0; i < 6; ++i) c.nees_axis(i) += e(i) * e(i) / m.covariance(i, i);
    c.mean_error += e / c.n;
    c.mean_error_se += e.cwiseAbs2() / c.n;
  }
  c.mean_error_se = ((c.mean_error_se - c.mean_error.cwiseAbs2()).cwiseMax(0.0) / c.n).cwiseSqrt();
  c.median_trans = median(et);
  c.rms_trans = std::sqrt(sq_t / c.n);
  c.rms_rot_deg = std::sqrt(sq_r / c.n) * 180.0 / M_PI;
  c.stated_sigma = std::sqrt(st / c.n);
  c.stated_rot_deg = std::sqrt(sr / c.n) * 180.0 / M_PI;
  for (double x : nees) c.nees += x / c.n;
  for (double x : nees_raw) c.nees_raw += x / c.n;
  c.nees_median = median(nees);
  c.nees_raw_median = median(nees_raw);
  c.nees_kf = c.n_kf > 0 ? kf / c.n_kf : 0.0;
  c.nees_other = c.n > c.n_kf ? other / (c.n - c.n_kf) : 0.0;
  c.nees_axis /= c.n;
  std::printf("%s stereo %.0f s: %d frames, %d valid steps (%d from a keyframe), %d keyframes; "
              "error median %.4f m, rms %.4f m %.3f deg; stated sigma %.4f m %.3f deg "
              "(variance scales %.2f / %.2f)\n"
              "  NEES/dof stated: mean %.2f, median %.2f (steps from a keyframe %.2f, others %.2f); "
              "per axis x %.2f y %.2f z %.2f rx %.2f ry %.2f rz %.2f\n"
              "  NEES/dof of the motion estimate's covariance alone: mean %.2f, median %.2f\n"
              "  composed steps: %.2f m, drift %.2f %% of the distance, %.2f deg; per-step mean error "
              "roll %+.4f pitch %+.4f yaw %+.4f deg (standard error %.4f %.4f %.4f)\n",
              scenario.c_str(), duration, c.frames, c.n, c.n_kf, c.keyframes, c.median_trans,
              c.rms_trans, c.rms_rot_deg, c.stated_sigma, c.stated_rot_deg, vopt.covariance_scale_translation,
              vopt.covariance_scale_rotation, c.nees,
              c.nees_median, c.nees_kf, c.nees_other, c.nees_axis(0), c.nees_axis(1),
              c.nees_axis(2), c.nees_axis(3), c.nees_axis(4), c.nees_axis(5), c.nees_raw,
              c.nees_raw_median, c.dist, c.drift_pct, c.drift_deg, c.mean_error(3) * 180.0 / M_PI,
              c.mean_error(4) * 180.0 / M_PI, c.mean_error(5) * 180.0 / M_PI, c.mean_error_se(3) * 180.0 / M_PI,
              c.mean_error_se(4) * 180.0 / M_PI, c.mean_error_se(5) * 180.0 / M_PI);
  return c;
}

void expectHonest(const Consistency& c) {
  ASSERT_GE(c.n, c.frames - 10);
  EXPECT_GT(c.nees, 0.5);
  EXPECT_LT(c.nees, 3.0);
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(c.nees_axis(i), 0.1) << "axis " << i;
    EXPECT_LT(c.nees_axis(i), 5.0) << "axis " << i;
  }
}

TEST(VisualSimConsistency, IndoorHallStereoCovariance) {
  const Consistency c = run("indoor_hall", 10.0, v::VisualOdometryOptions());
  expectHonest(c);
  // The motion estimate's covariance alone is too confident (why the scales exist): 2.4.
  EXPECT_GT(c.nees_raw, 1.5);
}

TEST(VisualSimConsistency, CorridorStereoCovarianceNotFittedToIt) {
  const Consistency c = run("corridor", 10.0, v::VisualOdometryOptions());
  expectHonest(c);
}

}  // namespace
