// Adaptive fusion against static fusion and the single modalities, on identical inputs, on
// the simulated scenarios with their fault schedules (the paper's accuracy and recovery
// claims), plus the fusion latency per frame.
//
// Each scenario is simulated once (IMU, LiDAR 16 rings, stereo, wheels) through the real
// front-ends; the estimator inputs are recorded and replayed into every configuration, so the
// configurations see exactly the same measurements. Every estimate starts from the true
// initial state and is evaluated against the ground truth at 20 Hz (the camera rate: recovery
// is counted in camera frames) with SE(3) alignment.
//
//   bench_fusion [--duration S] [--scenario FILE.yaml ...] [--seeds N] [--configs a,b,...]
//                [--trace] [--cache DIR] [--set NAME=VALUE ...]
//                [--trace-fine FROM TO] [--tum DIR] [--control]
// (--trace: once per second the error, the mode and every sensor's weight and state;
//  --trace-fine: the same, every 0.1 s between FROM and TO [s], with the score parts;
//  --cache: keep each scenario's recorded inputs in DIR/<name>_<duration>s.log and reuse them,
//  for repeated experiments on the estimator alone; delete the file after front-end changes;
//  --set: an estimator parameter, e.g. chain_span=10 or enable_complexity=0, see applySetting;
//  --tum: write DIR/<scenario>_<config>.tum and DIR/<scenario>_gt.tum for offline analysis;
//  --seeds N: each scenario also with its seed + 1 .. + N-1 (other noise and world details,
//  named <name>_seed<seed>), then the ATE over the seeds: one recording's ATE moves by 10-20%
//  with the noise, more than some of the differences the claims are about;
//  --control: also each recording with its faults removed (cached as <name>_control), every
//  configuration run on it too, and each fault's recovery counted against that run's error at
//  the same frames as well as against the pre-fault envelope, see eval::recoveryFramesAgainst)
// Before each recording's table: each sensor's steps against the truth, the chains built from
// them by age and the odometry composed over seconds (fusion_bench_consistency.h). Prints one
// table per scenario and a summary with the ratios against the baselines.
#include "dynamic_fusion_slam/core/eval/evaluator.h"
#include "dynamic_fusion_slam/core/eval/tum_io.h"
#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"
#include "dynamic_fusion_slam/core/fusion/graph_factors.h"
#include "dynamic_fusion_slam/core/fusion/input_checks.h"
#include "dynamic_fusion_slam/core/pipeline/input_log.h"
#include "dynamic_fusion_slam/core/pipeline/sim_stream.h"

#include "fusion_bench_consistency.h"
#include "fusion_bench_rows.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace dfs = dynamic_fusion_slam;
using namespace dfs::core;
using namespace dfs::bench;

namespace {

struct Config {
  std::string name;
  EstimatorOptions options;
};

/// --set NAME=VALUE: one estimator parameter changed before the configurations are derived
/// (so enable_* switches only matter to "adaptive", numbers to all). False: unknown name.
bool applySetting(const std::string& kv, SlidingWindowOptions* o) {
  const std::size_t eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string name = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  AdaptiveFusionOptions& a = o->adaptive;
  const std::map<std::string, double*> reals = {
      {"chain_span", &o->chain.span}, {"chain_frame_anchor_scale", &o->chain.frame_anchor_scale}, {"chain_max_step", &o->chain.max_step},
      {"chain_max_degeneracy", &o->chain.max_degeneracy},
      {"chain_lidar_drift", &o->chain.lidar_drift_translation},
      {"chain_visual_drift", &o->chain.visual_drift_translation},
      {"chain_lidar_drift_rotation", &o->chain.lidar_drift_rotation},
      {"chain_lidar_drift_per_sigma", &o->chain.lidar_drift_per_sigma},
      {"chain_lidar_drift_rotation_per_sigma", &o->chain.lidar_drift_rotation_per_sigma},
      {"chain_visual_drift_rotation", &o->chain.visual_drift_rotation},
      {"chain_slip_restart_ratio", &o->chain.slip_restart_ratio}, {"odometry_node_interval", &o->odometry_node_interval},
      {"odometry_covariance_scale", &o->odometry_covariance_scale}, {"init_sigma_tilt", &o->init_sigma_tilt},
      {"init_sigma_accel_bias", &o->init_sigma_accel_bias}, {"init_sigma_gyro_bias", &o->init_sigma_gyro_bias},
      {"imu_gyro_noise_density", &o->imu.gyro_noise_density}, {"imu_accel_noise_density", &o->imu.accel_noise_density},
      {"imu_gyro_random_walk", &o->imu.gyro_random_walk}, {"imu_accel_random_walk", &o->imu.accel_random_walk},
      {"alpha", &a.alpha}, {"temporal_prior", &a.temporal_prior},
      {"score_mahalanobis_gain", &a.score_mahalanobis_gain},
      {"score_entropy_gain", &a.score_entropy_gain}, {"score_failure_gain", &a.score_failure_gain},
      {"score_change_z", &a.score_change_z},
      {"score_glare_saturated_share", &a.score_glare_saturated_share},
      {"score_blur_min_variance", &a.score_blur_min_variance},
      {"gamma", &a.gamma}, {"lambda_robust", &a.lambda_robust}, {"tau", &a.tau},
      {"mi_penalty", &a.mi_penalty}, {"mi_significance_z", &a.mi_significance_z},
      {"kappa", &a.kappa}, {"c0", &a.c0},
      {"max_inflation", &a.max_inflation}, {"degraded_inflation", &a.degraded_inflation},
      {"complexity_weight_feature", &a.complexity_weight_feature},
      {"complexity_weight_motion", &a.complexity_weight_motion},
      {"complexity_weight_illumination", &a.complexity_weight_illumination},
      {"complexity_weight_geometry", &a.complexity_weight_geometry},
      {"complexity_feature_reference", &a.complexity_feature_reference},
      {"complexity_illumination_std", &a.complexity_illumination_std},
      {"max_weight", &a.max_weight}, {"degeneracy_threshold", &a.degeneracy_threshold},
      {"solver_time_budget", &a.solver_time_budget}, {"degenerate_sigma", &o->degenerate_sigma}};
  const std::map<std::string, int*> ints = {{"window_size", &a.window_size},
                                            {"max_iterations", &a.max_iterations},
                                            {"window_k", &a.window_k},
                                            {"complexity_window", &a.complexity_window},
                                            {"gate_max_consecutive", &a.gate_max_consecutive},
                                            {"conservative_exit_frames", &a.conservative_exit_frames},
                                            {"covariance_every", &o->covariance_every},
                                            {"chain_degenerate_min_run", &o->chain.degenerate_min_run}};
  const std::map<std::string, bool*> flags = {
      {"enable_adaptive_weights", &a.enable_adaptive_weights},
      {"enable_innovation_gate", &a.enable_innovation_gate}, {"adapt_gamma", &a.adapt_gamma},
      {"enable_robust_loss", &a.enable_robust_loss}, {"enable_unscented", &a.enable_unscented},
      {"enable_mutual_information", &a.enable_mutual_information},
      {"enable_complexity", &a.enable_complexity}, {"enable_health", &a.enable_health},
      {"enable_fault_tolerance", &a.enable_fault_tolerance},
      {"adapt_imu_noise", &o->adapt_imu_noise}, {"chain_degenerate", &o->chain.chain_degenerate}, {"chain_frames", &o->chain.frames},
      {"anchor_uncertainty", &o->anchor_uncertainty}};
  if (auto it = reals.find(name); it != reals.end()) {
    *it->second = v;
  } else if (auto it = ints.find(name); it != ints.end()) {
    *it->second = static_cast<int>(v);
  } else if (auto it = flags.find(name); it != flags.end()) {
    *it->second = v != 0.0;
  } else {
    return false;
  }
  return true;
}

/// Besides the named configurations, "adaptive+ID+ID..." or "static+ID+ID..." fuse the IMU
/// and the listed sensors only (ablations by sensor).
std::vector<Config> makeConfigs(const sim::ScenarioOptions& so, const std::vector<std::string>& sets,
                                const std::vector<std::string>& requested) {
  SlidingWindowOptions base;
  base.imu = simImuNoise(so.imu);
  for (const auto& kv : sets) applySetting(kv, &base);
  std::vector<Config> c;
  const auto add = [&c](const std::string& name, const SlidingWindowOptions& sw) {
    Config k;
    k.name = name;
    k.options.name = "sliding_window";
    k.options.sliding_window = sw;
    c.push_back(k);
  };
  add("adaptive", base);
  SlidingWindowOptions s = base;
  s.adaptive = s.adaptive.staticFusion();
  add("static", s);
  for (const char* id : {"lidar", "stereo", "wheel_odom"}) {
    SlidingWindowOptions one = s;
    one.use_imu = false;
    one.sensors = {id};
    add(std::string(id) + "_only", one);
  }
  SlidingWindowOptions imu = s;
  imu.sensors = {"none"};
  add("imu_only", imu);
  for (const char* id : {"lidar", "stereo"}) {  // static fusion of the IMU and one sensor
    SlidingWindowOptions pair = s;
    pair.sensors = {id};
    add(std::string(id) + "_imu", pair);
  }
  for (const std::string& name : requested) {
    std::stringstream ss(name);
    std::string head, id;
    std::getline(ss, head, '+');
    if (name.find('+') == std::string::npos || (head != "adaptive" && head != "static")) continue;
    SlidingWindowOptions subset = head == "adaptive" ? base : s;
    while (std::getline(ss, id, '+')) subset.sensors.insert(id);
    add(name, subset);
  }
  return c;
}

/// Once per second: the position error (unaligned, of the last estimate before the status, at
/// its own stamp), the mode and each sensor's weight, state and accepted/refused counts.
void printTrace(const ReplayResult& r, const Trajectory& gt, double fine_from, double fine_to) {
  double next = -1e300;
  std::size_t k = 0;
  for (const auto& st : r.status) {
    if (st.t < next) continue;
    next = st.t + (st.t >= fine_from && st.t < fine_to ? 0.1 : 1.0);
    while (k + 1 < r.trajectory.size() && r.trajectory[k + 1].t <= st.t) ++k;
    if (r.trajectory.empty()) continue;
    auto g = std::lower_bound(gt.begin(), gt.end(), r.trajectory[k].t,
                              [](const StampedPose& p, double x) { return p.t < x; });
    if (g == gt.end() || r.trajectory.empty()) continue;
    const double err = (r.trajectory[k].pose.translation() - g->pose.translation()).norm();
    const bool fine = st.t >= fine_from && st.t < fine_to;
    std::printf("  t %6.1f err %7.3f %-12s", st.t, err, fusionModeName(st.mode));
    for (const auto& s : st.sensors) {
      std::printf(" %s %.2f %s%s", s.sensor_id.c_str(), s.weight, sensorStateName(s.state),
                  s.gated ? "(gated)" : "");
      if (s.kind != SensorKind::Imu) std::printf(" %d/%d", s.accepted, s.rejected);
      // In the fine window also the score S and its parts (Mahalanobis, entropy, failure),
      // the mutual information and the complexity beta.
      if (fine) {
        std::printf(" [S %.2f m %.2f e %.2f f %.2f mi %.2f b %.2f]", s.score, s.score_mahalanobis,
                    s.score_entropy, s.score_failure, s.mutual_information, s.complexity_beta);
      }
    }
    std::printf("\n");
  }
}

/// One configuration on one recording; `control` (may be null): the same configuration's drift
/// on the recording without faults, against which each fault's recovery is counted too.
Row runConfig(const Config& cfg, const std::vector<RecordedInput>& inputs, const NavState& init,
              const Trajectory& gt, const std::vector<eval::FaultWindow>& faults, bool trace,
              double fine_from, double fine_to, const std::string& tum_path,
              const eval::DriftSeries* control = nullptr) {
  Row row;
  row.name = cfg.name;
  auto est = makeEstimator(cfg.options);
  if (!est) {
    row.error = "estimator options invalid: " + cfg.options.validate();
    return row;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const ReplayResult r = replayInputs(inputs, *est, &init, 0.05);
  row.replay_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (trace) printTrace(r, gt, fine_from, fine_to);
  std::string tum_error;
  if (!tum_path.empty() && !eval::writeTumFile(tum_path, r.trajectory, &tum_error)) {
    std::printf("  (no %s: %s)\n", tum_path.c_str(), tum_error.c_str());
  }
  eval::EvaluationOptions eo;
  eo.association.max_dt = 0.02;
  eo.gap_threshold = 0.5;
  const eval::EvaluationReport rep = eval::evaluate(gt, r.trajectory, faults, &r.covariances, eo, control);
  if (!rep.ok) {
    row.error = rep.error;
    return row;
  }
  row.ate = rep.ate.translation.rmse;
  row.tracking = rep.tracking.rate;
  if (rep.has_ici && rep.ici.ok) {
    row.ici = rep.ici.ici;
    row.mean_nees = rep.ici.mean_nees;
  }
  row.drift = rep.drift;
  double sum = 0.0;
  for (const auto& f : rep.faults) {
    ++row.faults;
    row.recovery.push_back(f.recovery);
    if (f.has_control) {
      const int frames = f.recovery_vs_control.ok ? f.recovery_vs_control.recovery_frames : -1;
      row.vs_control.push_back(frames);
      if (frames < 0) row.unrecovered_vs_control = true;
      row.worst_vs_control = std::max(row.worst_vs_control, frames);
    }
    if (f.recovery.ok && f.recovery.recovery_frames >= 0) {
      ++row.recovered;
      sum += f.recovery.recovery_frames;
      row.worst_recovery = std::max(row.worst_recovery, f.recovery.recovery_frames);
    }
  }
  if (row.recovered > 0) row.mean_recovery = sum / row.recovered;
  if (const auto* sw = dynamic_cast<const SlidingWindowEstimator*>(est.get())) {
    std::vector<double> ms;
    for (const auto& rec : sw->solveRecords()) ms.push_back(rec.compute_ms);
    row.median_ms = dfs_test::quantile(ms, 0.5);
    row.p99_ms = dfs_test::quantile(ms, 0.99);
    double s = 0.0;
    for (double v : ms) s += v;
    row.mean_ms = ms.empty() ? NAN : s / ms.size();
    double a = 0, b = 0, c = 0, it = 0, n = 0;
    for (const auto& rec : sw->solveRecords()) {
      a += rec.solve_ms;
      b += rec.marginalise_ms;
      c += rec.covariance_ms;
      it += rec.iterations;
      n += rec.nodes;
    }
    const double k = std::max<double>(1.0, sw->solveRecords().size());
    row.solve_ms = a / k;
    row.marg_ms = b / k;
    row.cov_ms = c / k;
    row.iterations = it / k;
    row.nodes = n / k;
  }
  return row;
}

/// The recorded front-end outputs of scenario @p so: from the cache when it has them, else
/// simulated and run through the front-ends (and cached). Prints the recording's header line.
bool obtainInputs(const sim::ScenarioOptions& so, const std::string& cache, InputLog* log) {
  const std::string seconds = std::to_string(static_cast<int>(so.duration));
  const std::string cached = cache.empty() ? "" : cache + "/" + so.name + "_" + seconds + "s.log";
  std::string why;
  if (!cached.empty() && loadInputLog(cached, log, &why)) {
    std::printf("\n== %s: %.0f s, %zu inputs from %s\n", so.name.c_str(), so.duration,
                log->inputs.size(), cached.c_str());
  } else {
    sim::Simulator simulator(so);
    Pipeline recorder(std::make_unique<RecordingEstimator>(&log->inputs));
    SimFrontEnds fe;
    const std::string err = configureSimFrontEnds(recorder, simulator, fe);
    if (!err.empty()) {
      std::fprintf(stderr, "%s: %s\n", so.name.c_str(), err.c_str());
      return false;
    }
    SimStreamSink sink(recorder, simulator.rig(), fe);
    const auto t0 = std::chrono::steady_clock::now();
    simulator.run(sink);
    const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<double> frontend_ms;
    for (const auto& l : recorder.latencies()) frontend_ms.push_back(l.milliseconds);
    std::printf("\n== %s: %.0f s, %zu inputs (%ld lidar sweeps / %ld valid, %ld camera frames / "
                "%ld valid), simulated + front-ends in %.1f s; front-end ms median %.1f p99 %.1f\n",
                so.name.c_str(), so.duration, log->inputs.size(), recorder.lidarSweeps(),
                recorder.lidarValid(), recorder.visualFrames(), recorder.visualValid(), sim_s,
                dfs_test::quantile(frontend_ms, 0.5), dfs_test::quantile(frontend_ms, 0.99));
    log->ground_truth = sink.ground_truth;
    log->ground_truth_states = sink.ground_truth_states;
    if (!cached.empty() && !saveInputLog(cached, *log, &why)) {
      std::printf("  (not cached: %s)\n", why.c_str());
    }
  }
  if (log->ground_truth_states.empty()) {
    std::fprintf(stderr, "%s: no ground truth\n", so.name.c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  double duration = 60.0;
  std::vector<std::string> scenarios;
  std::vector<std::string> only;
  bool trace = false;
  bool with_control = false;  // also each recording without its faults: recovery against it
  std::string cache, tum_dir;
  std::vector<std::string> sets;
  double fine_from = 0.0, fine_to = 0.0;
  int seeds = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--duration" && i + 1 < argc) {
      duration = std::atof(argv[++i]);
    } else if (a == "--scenario" && i + 1 < argc) {
      scenarios.push_back(argv[++i]);
    } else if (a == "--set" && i + 1 < argc) {
      sets.push_back(argv[++i]);
      SlidingWindowOptions probe;
      if (!applySetting(sets.back(), &probe)) {
        std::fprintf(stderr, "unknown --set %s\n", sets.back().c_str());
        return 2;
      }
    } else if (a == "--cache" && i + 1 < argc) {
      cache = argv[++i];
    } else if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
      if (seeds < 1 || seeds > 100) {
        std::fprintf(stderr, "--seeds %s not in [1, 100]\n", argv[i]);
        return 2;
      }
    } else if (a == "--tum" && i + 1 < argc) {
      tum_dir = argv[++i];
    } else if (a == "--trace") {
      trace = true;
    } else if (a == "--control") {
      with_control = true;
    } else if (a == "--trace-fine" && i + 2 < argc) {
      trace = true;
      fine_from = std::atof(argv[++i]);
      fine_to = std::atof(argv[++i]);
    } else if (a == "--configs" && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      std::string item;
      while (std::getline(ss, item, ',')) only.push_back(item);
    } else {
      std::fprintf(stderr, "usage: bench_fusion [--duration S] [--scenario FILE.yaml ...] [--seeds N] [--configs a,b] [--trace] [--trace-fine FROM TO] [--control] [--cache DIR] [--set NAME=VALUE ...] [--tum DIR]\n");
      return 2;
    }
  }
  if (scenarios.empty()) {
    for (const char* s : {"indoor_hall_faults", "outdoor_park_faults", "corridor_faults"}) {
      scenarios.push_back(std::string(DFS_SOURCE_DIR) + "/scenarios/" + s + ".yaml");
    }
  }
  RowsBySeed by_seed;
  for (const auto& file : scenarios) {
    by_seed.emplace_back(sim::loadScenario(file).name, std::vector<Recording>());
    for (int k = 0; k < seeds; ++k) {
      sim::ScenarioOptions so = sim::loadScenario(file);
      // Seed k > 0: another realisation of the same scenario (noise, world details), cached
      // under its own name; k = 0 is the scenario as written.
      if (k > 0) {
        so.seed += static_cast<std::uint64_t>(k);
        so.name += "_seed" + std::to_string(so.seed);
      }
      so.duration = std::min(so.duration, duration);
      so.camera.mode = sim::CameraMode::Stereo;
      const std::vector<eval::FaultWindow> faults = simFaultWindows(so);
      by_seed.back().second.push_back(Recording{so.name, {}});
      std::vector<Row>& rows = by_seed.back().second.back().rows;
      InputLog log;
      if (!obtainInputs(so, cache, &log)) return 1;
      InputLog control;
      if (with_control) {
        sim::ScenarioOptions sc = so;
        sc.faults.clear();
        sc.name += "_control";
        if (!obtainInputs(sc, cache, &control)) return 1;
      }
      const std::vector<RecordedInput>& inputs = log.inputs;
      printConsistency(inputs, log.ground_truth);
      SlidingWindowOptions chain_probe;  // the chain options as --set leaves them
      for (const auto& kv : sets) applySetting(kv, &chain_probe);
      printChainConsistency(inputs, log.ground_truth, chain_probe.effectiveChain());
      printOdometryConsistency(inputs, log.ground_truth);
      std::printf("faults:");
      for (const auto& f : so.faults) std::printf(" %s/%s %.0f-%.0f", sim::faultKindName(f.kind), f.sensor.c_str(), f.start, f.end);
      std::printf("\n%-12s %9s %9s %11s %9s %9s %9s %9s %8s\n", "config", "ATE[m]", "tracking",
                  "recovered", "mean_rec", "worst", "med_ms", "p99_ms", "replay_s");
      const NavState init = log.ground_truth_states.front();
      std::string tum_error;
      if (!tum_dir.empty() &&
          !eval::writeTumFile(tum_dir + "/" + so.name + "_gt.tum", log.ground_truth, &tum_error)) {
        std::printf("  (no ground-truth file: %s)\n", tum_error.c_str());
      }
      for (const Config& c : makeConfigs(so, sets, only)) {
        if (!only.empty() && std::find(only.begin(), only.end(), c.name) == only.end()) continue;
        const std::string tum = tum_dir.empty() ? "" : tum_dir + "/" + so.name + "_" + c.name + ".tum";
        Row rc;  // the same configuration without the faults (--control)
        if (with_control) {
          rc = runConfig(c, control.inputs, control.ground_truth_states.front(), control.ground_truth, faults,
                         false, 0.0, 0.0, "");
        }
        const bool has_control = with_control && rc.error.empty() && !rc.drift.values.empty();
        Row r = runConfig(c, inputs, init, log.ground_truth, faults, trace, fine_from, fine_to, tum,
                          has_control ? &rc.drift : nullptr);
        if (has_control) r.control_ate = rc.ate;
        rows.push_back(r);
        if (!r.error.empty()) {
          std::printf("%-12s failed: %s\n", r.name.c_str(), r.error.c_str());
          continue;
        }
        std::printf("%-12s %9.3f %9.3f %6d/%-4d %9.1f %9d %9.2f %9.2f %8.1f\n", r.name.c_str(), r.ate,
                    r.tracking, r.recovered, r.faults, r.mean_recovery, r.worst_recovery, r.median_ms,
                    r.p99_ms, r.replay_s);
        std::printf("%-12s   recovery per fault [frames] (envelope = pre-fault mean + margin [mm]):", "");
        for (std::size_t i = 0; i < r.recovery.size() && i < faults.size(); ++i) {
          std::printf(" %.0f-%.0f: %d (%.1f)", faults[i].t0, faults[i].t1, r.recovery[i].recovery_frames,
                      1e3 * r.recovery[i].envelope);
        }
        std::printf("\n");
        if (!r.vs_control.empty()) {
          std::printf("%-12s   against the run without faults [frames]:", "");
          for (std::size_t i = 0; i < r.vs_control.size() && i < faults.size(); ++i) {
            std::printf(" %.0f-%.0f: %d", faults[i].t0, faults[i].t1, r.vs_control[i]);
          }
          // What the envelope counts where nothing happened: the place's own drift.
          std::printf("\n%-12s   the run without faults: ATE %.3f m; against its own envelope [frames]:", "", rc.ate);
          for (std::size_t i = 0; i < rc.recovery.size() && i < faults.size(); ++i) {
            std::printf(" %.0f-%.0f: %d", faults[i].t0, faults[i].t1, rc.recovery[i].recovery_frames);
          }
          std::printf("\n");
        }
        std::printf("%-12s   output covariance: ICI %.3f (share within its 3 sigma), position NEES mean %.1f (3 dof)\n",
                    "", r.ici, r.mean_nees);
        std::printf("%-12s   mean per solve: %.2f ms total = solve %.2f + marginalise %.2f + covariance %.2f; %.1f iterations, %.1f nodes\n",
                    "", r.mean_ms, r.solve_ms, r.marg_ms, r.cov_ms, r.iterations, r.nodes);
      }
      std::fflush(stdout);
    }
  }
  std::printf("\n== summary: ATE reduction of adaptive fusion (1 - adaptive / baseline)%s\n",
              with_control ? "; [ceiling]: the reduction of a fusion that undid every effect of the faults and "
                             "was otherwise the baseline (1 - baseline without faults / baseline)"
                           : "");
  for (const auto& sc : by_seed) {
    for (const auto& rec : sc.second) {
      const Row* adaptive = nullptr;
      for (const auto& r : rec.rows)
        if (r.name == "adaptive") adaptive = &r;
      if (!adaptive || !std::isfinite(adaptive->ate)) continue;
      std::printf("%-22s", rec.name.c_str());
      for (const auto& r : rec.rows) {
        if (r.name == "adaptive" || !std::isfinite(r.ate)) continue;
        std::printf(" vs %s %+.0f%%", r.name.c_str(), 100.0 * (1.0 - adaptive->ate / r.ate));
        if (std::isfinite(r.control_ate)) std::printf(" [%+.0f%%]", 100.0 * (1.0 - r.control_ate / r.ate));
      }
      std::printf("\n");
    }
  }
  if (seeds > 1) printSeedSummary(by_seed);
  return 0;
}
