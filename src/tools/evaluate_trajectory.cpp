/**
 * @file evaluate_trajectory.cpp
 * @brief Command-line trajectory evaluation: ATE, RPE, tracking rate, recovery after faults and
 * the project's indices ICI, ATI, FTS (docs/metrics.md). Uses the ROS-free core only.
 *
 * evaluate_trajectory --gt GT.tum --est EST.tum [--align se3|sim3|none|first] [--max-dt 0.02]
 *   [--faults t0:t1,t0:t1] [--cov EST.cov] [--rpe-delta 1.0[,2,5]] [--rpe-frames N]
 *   [--json out.json] [--time-offset S] [--interpolate] [--gap S] [--span gt|est]
 *   [--drift-window N] [--sort]
 * Exit 0 on success, 1 on bad input (with a message on stderr).
 */
#include "dynamic_fusion_slam/core/eval/covariance_io.h"
#include "dynamic_fusion_slam/core/eval/evaluator.h"
#include "dynamic_fusion_slam/core/eval/recovery.h"
#include "dynamic_fusion_slam/core/eval/report.h"
#include "dynamic_fusion_slam/core/eval/tum_io.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace eval = dynamic_fusion_slam::core::eval;

namespace {

constexpr const char* kUsage =
    "usage: evaluate_trajectory --gt GT.tum --est EST.tum [options]\n"
    "  --align se3|sim3|none|first  alignment of the estimate (default se3)\n"
    "  --max-dt S                   stamp association tolerance [s] (default 0.02)\n"
    "  --time-offset S              added to the estimate stamps [s] (default 0)\n"
    "  --interpolate                interpolate the ground truth at the estimate stamps\n"
    "  --faults t0:t1,t0:t1         fault windows [s] (ground-truth clock)\n"
    "  --cov EST.cov                per-pose 3x3 position covariances (t + 9 values) for ICI\n"
    "  --rpe-delta L[,L...]         RPE segment lengths [m] (default 1,2,5)\n"
    "  --rpe-frames N               RPE over N frames instead of metres\n"
    "  --gap S                      tracking gap counted as lost [s] (default 0.2)\n"
    "  --span gt|est                tracking-rate span: whole ground truth (default) or\n"
    "                               clipped to the estimate's first..last stamp\n"
    "  --drift-window N             frames of the local drift used for recovery (default 10)\n"
    "  --sort                       accept unsorted files (sorted, duplicate stamps dropped)\n"
    "  --json FILE                  also write every figure as JSON\n";

struct Args {
  std::string gt;
  std::string est;
  std::string cov;
  std::string json;
  std::string faults;
  std::string span = "gt";
  bool sort = false;
  eval::EvaluationOptions options;
};

int fail(const std::string& message) {
  std::cerr << "evaluate_trajectory: " << message << "\n";
  return 1;
}

bool parseDouble(const std::string& text, double* value) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

bool parseInt(const std::string& text, int* value) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 1 || v > 1000000) return false;
  *value = static_cast<int>(v);
  return true;
}

bool parseList(const std::string& text, std::vector<double>* values) {
  values->clear();
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double v = 0.0;
    if (!parseDouble(item, &v)) return false;
    values->push_back(v);
  }
  return !values->empty();
}

/// Parse argv into `args`; returns an error message, empty on success ("help" for --help).
std::string parseArgs(int argc, char** argv, Args* args) {
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (key == "-h" || key == "--help") return "help";
    if (key == "--interpolate") {
      args->options.association.interpolate = true;
      continue;
    }
    if (key == "--sort") {
      args->sort = true;
      continue;
    }
    if (i + 1 >= argc) return "missing value after " + key;
    const std::string value = argv[++i];
    double d = 0.0;
    int n = 0;
    if (key == "--gt") {
      args->gt = value;
    } else if (key == "--est") {
      args->est = value;
    } else if (key == "--cov") {
      args->cov = value;
    } else if (key == "--json") {
      args->json = value;
    } else if (key == "--faults") {
      args->faults = value;
    } else if (key == "--align") {
      if (!eval::parseAlignmentMode(value, &args->options.alignment)) {
        return "unknown alignment '" + value + "' (se3, sim3, none, first)";
      }
    } else if (key == "--max-dt") {
      if (!parseDouble(value, &d) || d < 0.0) return "bad --max-dt '" + value + "'";
      args->options.association.max_dt = d;
    } else if (key == "--time-offset") {
      if (!parseDouble(value, &d)) return "bad --time-offset '" + value + "'";
      args->options.association.time_offset = d;
    } else if (key == "--rpe-delta") {
      if (!parseList(value, &args->options.rpe.segment_lengths)) {
        return "bad --rpe-delta '" + value + "'";
      }
      args->options.rpe.mode = eval::RpeMode::Distance;
    } else if (key == "--rpe-frames") {
      if (!parseInt(value, &n)) return "bad --rpe-frames '" + value + "'";
      args->options.rpe.mode = eval::RpeMode::Frames;
      args->options.rpe.delta_frames = n;
    } else if (key == "--gap") {
      if (!parseDouble(value, &d) || !(d > 0.0)) return "bad --gap '" + value + "'";
      args->options.gap_threshold = d;
    } else if (key == "--span") {
      if (value != "gt" && value != "est") return "bad --span '" + value + "' (gt or est)";
      args->span = value;
    } else if (key == "--drift-window") {
      if (!parseInt(value, &n)) return "bad --drift-window '" + value + "'";
      args->options.drift_window_frames = n;
    } else {
      return "unknown option " + key;
    }
  }
  if (args->gt.empty() || args->est.empty()) return "--gt and --est are required";
  const std::string bad = args->options.validate();
  if (!bad.empty()) return bad;
  return "";
}

/// Report skipped lines of a file on stderr.
void noteSkipped(const std::string& what, const eval::TumReadResult& r) {
  if (r.skipped_malformed + r.skipped_nonfinite + r.duplicates_dropped == 0) return;
  std::cerr << "warning: " << what << ": skipped " << r.skipped_malformed << " malformed and "
            << r.skipped_nonfinite << " non-finite lines, dropped " << r.duplicates_dropped
            << " duplicate stamps\n";
  for (const std::string& p : r.problems) std::cerr << "  " << p << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  const std::string parse_error = parseArgs(argc, argv, &args);
  if (parse_error == "help") {
    std::cout << kUsage;
    return 0;
  }
  if (!parse_error.empty()) {
    std::cerr << kUsage;
    return fail(parse_error);
  }

  eval::TumReadOptions read_options;
  read_options.sort_if_unsorted = args.sort;
  const eval::TumReadResult gt = eval::readTumFile(args.gt, read_options);
  const std::string sort_hint = args.sort ? "" : " (--sort accepts unsorted files)";
  if (!gt.ok) return fail("ground truth: " + gt.error + (gt.sorted ? "" : sort_hint));
  noteSkipped("ground truth " + args.gt, gt);
  const eval::TumReadResult est = eval::readTumFile(args.est, read_options);
  if (!est.ok) return fail("estimate: " + est.error + (est.sorted ? "" : sort_hint));
  noteSkipped("estimate " + args.est, est);

  std::vector<eval::FaultWindow> faults;
  if (!args.faults.empty()) {
    std::string error;
    if (!eval::parseFaultWindows(args.faults, &faults, &error)) return fail(error);
  }
  eval::CovarianceReadResult cov;
  if (!args.cov.empty()) {
    cov = eval::readCovariancesFile(args.cov);
    if (!cov.ok) return fail("covariances: " + cov.error);
    if (cov.skipped_malformed + cov.skipped_nonfinite > 0) {
      std::cerr << "warning: covariances " << args.cov << ": skipped " << cov.skipped_malformed
                << " malformed and " << cov.skipped_nonfinite << " non-finite lines\n";
    }
  }
  if (args.span == "est") {
    args.options.span_begin = est.trajectory.front().t + args.options.association.time_offset;
    args.options.span_end = est.trajectory.back().t + args.options.association.time_offset;
    if (!(args.options.span_end > args.options.span_begin)) {
      return fail("--span est needs an estimate covering a time span");
    }
  }

  const eval::EvaluationReport report =
      eval::evaluate(gt.trajectory, est.trajectory, faults,
                     args.cov.empty() ? nullptr : &cov.covariances, args.options);
  if (!args.json.empty()) {
    std::ofstream out(args.json);
    out << eval::reportToJson(report);
    if (!out) return fail("cannot write " + args.json);
  }
  if (!report.ok) return fail(report.error);
  std::cout << eval::formatReportTable(report);
  if (args.span == "gt" && report.tracking.ok && report.tracking.rate < 0.5) {
    std::cerr << "note: the estimate covers little of the ground-truth span; use --span est "
                 "when the ground truth is longer than the evaluated run\n";
  }
  return 0;
}
