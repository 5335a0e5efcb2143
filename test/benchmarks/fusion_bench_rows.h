// bench_fusion's result rows and the summary over the seeds of each scenario (--seeds).
#pragma once

#include "dynamic_fusion_slam/core/eval/evaluator.h"
#include "quantile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace dynamic_fusion_slam {
namespace bench {

namespace eval = core::eval;

/// One configuration's results on one recording.
struct Row {
  std::string name;
  double ate = NAN;
  double tracking = NAN;
  int recovered = 0, faults = 0, worst_recovery = -1;
  double mean_recovery = NAN;
  double median_ms = NAN, p99_ms = NAN, mean_ms = NAN;
  double replay_s = 0.0;
  double ici = NAN, mean_nees = NAN;  ///< output consistency (eval/indices.h), position, 3 dof
  double control_ate = NAN;            ///< --control: the same configuration without the faults
  double solve_ms = NAN, marg_ms = NAN, cov_ms = NAN, iterations = NAN, nodes = NAN;
  std::vector<eval::RecoveryResult> recovery;  ///< per fault, in the schedule's order
  eval::DriftSeries drift;                     ///< the per-frame error the recoveries use
  std::vector<int> vs_control;                 ///< --control: per fault, against the control run
  int worst_vs_control = -1;
  bool unrecovered_vs_control = false;
  std::string error;
};

/// One recording (a scenario with one seed; its name carries the seed) and its rows.
struct Recording {
  std::string name;
  std::vector<Row> rows;
};

/// Per scenario (the name in its file), per seed: its recording.
using RowsBySeed = std::vector<std::pair<std::string, std::vector<Recording>>>;

/// Over the seeds of each scenario: per configuration the mean and standard deviation of the
/// ATE and the worst recovery of any seed, then the reduction of adaptive fusion against each
/// baseline from the mean ATEs and per seed, and with --control its ceiling: the reduction of a
/// fusion that undid every effect of the faults and was otherwise the baseline, 1 - the
/// baseline's mean ATE without the faults / its mean ATE with them. Where the faults cost the
/// baseline little, no fault handling reaches a large reduction; only being more accurate than
/// the baseline without faults would.
inline void printSeedSummary(const RowsBySeed& by_seed) {
  std::printf("\n== over seeds: ATE mean +- std [m] (worst recovery of any seed [frames]); "
              "reduction 1 - adaptive / baseline of the means (per seed)\n");
  for (const auto& sc : by_seed) {
    std::vector<std::string> names;
    for (const auto& rec : sc.second)
      for (const auto& r : rec.rows)
        if (std::find(names.begin(), names.end(), r.name) == names.end()) names.push_back(r.name);
    std::map<std::string, std::vector<double>> ate;  // per config, per seed (NAN: missing)
    std::map<std::string, std::vector<double>> control;  // the same without the faults (--control)
    std::map<std::string, int> worst, worst_control;
    std::map<std::string, bool> unrecovered, unrecovered_control, has_control;
    for (const auto& rec : sc.second) {
      for (const auto& n : names) {
        double v = NAN, vc = NAN;
        for (const auto& r : rec.rows) {
          if (r.name != n || !r.error.empty()) continue;
          v = r.ate;
          vc = r.control_ate;
          worst[n] = std::max(worst[n], r.worst_recovery);
          if (r.recovered < r.faults) unrecovered[n] = true;
          if (!r.vs_control.empty()) {
            has_control[n] = true;
            worst_control[n] = std::max(worst_control[n], r.worst_vs_control);
            if (r.unrecovered_vs_control) unrecovered_control[n] = true;
          }
        }
        ate[n].push_back(v);
        control[n].push_back(vc);
      }
    }
    std::printf("%s (%zu seeds)\n", sc.first.c_str(), sc.second.size());
    auto mean = [](const std::vector<double>& v) {
      double s = 0.0;
      int n = 0;
      for (double x : v)
        if (std::isfinite(x)) s += x, ++n;
      return n ? s / n : NAN;
    };
    for (const auto& n : names) {
      const std::vector<double>& v = ate[n];
      const double m = mean(v);
      if (!std::isfinite(m)) {  // e.g. wheels only where there are no wheels
        std::printf("  %-28s no ATE\n", n.c_str());
        continue;
      }
      double ss = 0.0;
      int cnt = 0;
      for (double x : v)
        if (std::isfinite(x)) ss += (x - m) * (x - m), ++cnt;
      const double sd = cnt > 1 ? std::sqrt(ss / (cnt - 1)) : 0.0;
      std::printf("  %-28s %.3f +- %.3f (worst %d%s", n.c_str(), m, sd, worst[n],
                  unrecovered[n] ? ", a fault never recovered" : "");
      if (has_control[n]) {
        std::printf("; against the runs without faults %d%s", worst_control[n],
                    unrecovered_control[n] ? ", a fault never recovered" : "");
      }
      std::printf(")");
      if (n != "adaptive" && ate.count("adaptive")) {
        std::printf("  adaptive %+.0f%% (", 100.0 * (1.0 - mean(ate["adaptive"]) / m));
        for (std::size_t k = 0; k < v.size(); ++k) {
          std::printf("%s%+.0f%%", k ? " " : "", 100.0 * (1.0 - ate["adaptive"][k] / v[k]));
        }
        std::printf(")");
        // Seeds where a run is missing from either mean are left out of both (NAN in either).
        std::vector<double> with_faults, without;
        for (std::size_t k = 0; k < v.size() && k < control[n].size(); ++k) {
          if (!std::isfinite(v[k]) || !std::isfinite(control[n][k])) continue;
          with_faults.push_back(v[k]);
          without.push_back(control[n][k]);
        }
        if (!with_faults.empty()) {
          std::printf(" [ceiling %+.0f%%]", 100.0 * (1.0 - mean(without) / mean(with_faults)));
        }
      }
      std::printf("\n");
    }
  }
}

}  // namespace bench
}  // namespace dynamic_fusion_slam
