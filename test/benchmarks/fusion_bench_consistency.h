// bench_fusion's checks of the recorded front-end outputs against the truth: each step's error
// against its stated covariance, and the chains the estimator builds from the steps
// (measurement_chain.h) against the chain covariance's model (twice the step's plus the drift
// per metre travelled), and odometry composed over seconds (odometry_buffer.h) against its
// composed covariance (which takes the increments' errors as white).
#pragma once

#include "dynamic_fusion_slam/core/fusion/graph_factors.h"
#include "dynamic_fusion_slam/core/fusion/input_checks.h"
#include "dynamic_fusion_slam/core/fusion/measurement_chain.h"
#include "dynamic_fusion_slam/core/fusion/odometry_buffer.h"
#include "dynamic_fusion_slam/core/pipeline/sim_stream.h"

#include "fusion_bench_rows.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace bench {

/// The ground-truth pose nearest to @p t, when one is within 6 ms of it.
inline bool truthAt(const core::Trajectory& gt, double t, core::Pose3* pose) {
  if (gt.empty()) return false;
  auto it = std::lower_bound(gt.begin(), gt.end(), t,
                             [](const core::StampedPose& p, double x) { return p.t < x; });
  if (it == gt.end()) --it;
  if (it != gt.begin() && std::abs((it - 1)->t - t) < std::abs(it->t - t)) --it;
  if (std::abs(it->t - t) > 0.006) return false;
  *pose = it->pose;
  return true;
}

/// Errors of measurements against the truth, and their stated covariances.
struct ErrorStats {
  int n = 0;
  double et = 0, er = 0, st = 0;  ///< sums of squared translation / rotation errors, trace
  double sr = 0;                  ///< sum of the rotation block's trace
  std::vector<double> t, ne;      ///< translation error norms, NEES per dimension

  void add(const core::SensorMeasurement& m, const core::Pose3& a, const core::Pose3& b) {
    const core::Vec6 e = core::relativePoseError(m.pose, a, b);
    ++n;
    et += e.head<3>().squaredNorm();
    t.push_back(e.head<3>().norm());
    er += e.tail<3>().squaredNorm();
    if (core::isValidCovariance(m.covariance)) ne.push_back(e.dot(m.covariance.ldlt().solve(e)) / 6.0);
    st += m.covariance.topLeftCorner<3, 3>().trace();
    sr += m.covariance.bottomRightCorner<3, 3>().trace();
  }
  double meanNees() const {
    double s = 0.0;
    for (double x : ne) s += x;
    return ne.empty() ? NAN : s / static_cast<double>(ne.size());
  }
};

/// Each sensor's measurements against the truth: RMS translation / rotation error and the
/// normalised estimation error squared per dimension (1 for an honest covariance).
inline void printConsistency(const std::vector<core::RecordedInput>& inputs, const core::Trajectory& gt) {
  std::map<std::string, ErrorStats> acc;
  for (const auto& in : inputs) {
    if (in.imu || !in.measurement.valid || in.measurement.absolute) continue;
    const core::SensorMeasurement& m = in.measurement;
    core::Pose3 a, b;
    if (!truthAt(gt, m.t_start, &a) || !truthAt(gt, m.t_end, &b)) continue;
    acc[m.sensor_id].add(m, a, b);
  }
  for (const auto& kv : acc) {
    const ErrorStats& x = kv.second;
    std::printf("  %-11s %5d meas: rms error %.4f m (median %.4f) %.3f deg, stated sigma %.4f m, "
                "NEES/dof mean %.2f median %.2f\n",
                kv.first.c_str(), x.n, std::sqrt(x.et / x.n), dfs_test::quantile(x.t, 0.5),
                std::sqrt(x.er / x.n) * 180 / M_PI, std::sqrt(x.st / x.n), x.meanNees(),
                dfs_test::quantile(x.ne, 0.5));
  }
}

/**
 * The chains built from each chained sensor's steps by MeasurementChains with @p options
 * (every anchor known, no consistency gate: the front-end's frame alone) against the truth,
 * by the chain's age (its end minus its anchor): whether the chained covariance, twice the
 * step's plus the drift per metre travelled (frames off), states the chain's error honestly.
 * A chain's first link is left out (it is the step).
 */
inline void printChainConsistency(const std::vector<core::RecordedInput>& inputs, const core::Trajectory& gt,
                                  core::ChainOptions options) {
  options.frames = false;  // the chain's error against the truth includes its anchor's
  core::MeasurementChains chains(options);
  const double edges[] = {0.0, 1.0, 3.0, 10.0, 1e9};
  constexpr int kBins = 4;
  std::map<std::string, std::vector<ErrorStats>> acc;
  for (const auto& in : inputs) {
    if (in.imu || !in.measurement.valid || !chains.chains(in.measurement)) continue;
    const core::SensorMeasurement& m = in.measurement;
    const core::SensorMeasurement z = chains.extend(m, [](double) { return true; });
    chains.close(m.sensor_id, m.t_end, false);
    if (chains.links(m.sensor_id) < 2 || z.t_start >= m.t_start) continue;
    core::Pose3 a, b;
    if (!truthAt(gt, z.t_start, &a) || !truthAt(gt, z.t_end, &b)) continue;
    const double age = z.t_end - z.t_start;
    std::vector<ErrorStats>& bins = acc[m.sensor_id];
    bins.resize(kBins);
    for (int i = 0; i < kBins; ++i) {
      if (age >= edges[i] && age < edges[i + 1]) bins[i].add(z, a, b);
    }
  }
  for (const auto& kv : acc) {
    std::printf("  %-11s chains by age:", kv.first.c_str());
    for (int i = 0; i < kBins; ++i) {
      const ErrorStats& x = kv.second[i];
      if (x.n == 0) continue;
      std::printf(" [%.0f-%.0f s] %d: rms %.4f m stated %.4f, %.2f mrad stated %.2f, NEES/dof %.2f (median %.2f);",
                  edges[i], std::min(edges[i + 1], options.span), x.n, std::sqrt(x.et / x.n),
                  std::sqrt(x.st / x.n), 1e3 * std::sqrt(x.er / x.n), 1e3 * std::sqrt(x.sr / x.n),
                  x.meanNees(), dfs_test::quantile(x.ne, 0.5));
    }
    std::printf("\n");
  }
}

/**
 * Each odometry sensor's increments composed over @p horizons seconds (OdometryBuffer, from
 * every whole second on) against the truth: the composed covariance treats the increments'
 * errors as independent, so a NEES growing with the horizon measures their correlation (e.g. a
 * wheel slip that lasts).
 */
inline void printOdometryConsistency(const std::vector<core::RecordedInput>& inputs,
                                     const core::Trajectory& gt,
                                     const std::vector<double>& horizons = {0.5, 2.0, 5.0}) {
  std::map<std::string, core::OdometryBuffer> buffers;
  for (const auto& in : inputs) {
    if (in.imu || !in.measurement.valid || in.measurement.kind != core::SensorKind::Odometry) continue;
    auto it = buffers.emplace(in.measurement.sensor_id, core::OdometryBuffer(0.05, 1e9)).first;
    it->second.add(in.measurement);
  }
  for (const auto& kv : buffers) {
    const core::OdometryBuffer& buf = kv.second;
    if (buf.empty()) continue;
    std::printf("  %-11s composed over:", kv.first.c_str());
    for (double h : horizons) {
      ErrorStats x;
      for (double t0 = std::ceil(buf.coveredFrom()); t0 + h <= buf.coveredUntil(); t0 += 1.0) {
        core::SensorMeasurement z;
        core::Pose3 a, b;
        if (!buf.compose(t0, t0 + h, &z) || !truthAt(gt, t0, &a) || !truthAt(gt, t0 + h, &b)) continue;
        x.add(z, a, b);
      }
      if (x.n == 0) continue;
      std::printf(" [%.1f s] %d: rms %.4f m stated %.4f NEES/dof %.2f (median %.2f);", h, x.n,
                  std::sqrt(x.et / x.n), std::sqrt(x.st / x.n), x.meanNees(), dfs_test::quantile(x.ne, 0.5));
    }
    std::printf("\n");
  }
}

}  // namespace bench
}  // namespace dynamic_fusion_slam
