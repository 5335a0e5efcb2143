#include "dynamic_fusion_slam/core/eval/recovery.h"

#include "dynamic_fusion_slam/core/eval/association.h"
#include "dynamic_fusion_slam/core/eval/tum_io.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

std::string RecoveryOptions::validate() const {
  if (pre_window_frames < 1) return "pre_window_frames must be >= 1";
  if (min_pre_frames < 2) return "min_pre_frames must be >= 2";
  if (min_pre_frames > pre_window_frames) return "min_pre_frames exceeds pre_window_frames";
  if (!(k_sigma >= 0.0) || !std::isfinite(k_sigma)) return "k_sigma must be finite and >= 0";
  if (!(min_margin >= 0.0) || !std::isfinite(min_margin)) {
    return "min_margin must be finite and >= 0";
  }
  if (hold_frames < 1) return "hold_frames must be >= 1";
  return "";
}

namespace {

/// recoveryFrames with an optional per-frame reference (aligned with the stamps): a frame is
/// inside when its error <= reference + margin, or <= pre-fault mean + margin without one.
RecoveryResult recoveryImpl(const std::vector<double>& stamps, const std::vector<double>& errors,
                            const std::vector<double>* reference, const FaultWindow& fault,
                            const RecoveryOptions& options,
                            const std::vector<FaultWindow>& excluded) {
  RecoveryResult r;
  const std::string bad = options.validate();
  if (!bad.empty()) {
    r.error = "recovery: invalid options: " + bad;
    return r;
  }
  if (stamps.size() != errors.size() || (reference && reference->size() != stamps.size())) {
    r.error = "recovery: stamps, errors (and reference) differ in size";
    return r;
  }
  if (!std::isfinite(fault.t0) || !std::isfinite(fault.t1) || fault.t1 < fault.t0) {
    r.error = "recovery: invalid fault window (need finite t0 <= t1)";
    return r;
  }
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    if (!(stamps[i] > stamps[i - 1])) {
      r.error = "recovery: stamps are not strictly increasing";
      return r;
    }
  }
  // Pre-fault envelope from the last pre_window_frames finite errors before t0 outside the
  // excluded windows.
  const auto inExcluded = [&excluded](double t) {
    for (const FaultWindow& w : excluded) {
      if (t >= w.t0 && t <= w.t1) return true;
    }
    return false;
  };
  std::vector<double> pre;
  const std::size_t first_in_fault = static_cast<std::size_t>(
      std::lower_bound(stamps.begin(), stamps.end(), fault.t0) - stamps.begin());
  const std::size_t window = static_cast<std::size_t>(options.pre_window_frames);
  for (std::size_t i = first_in_fault; i > 0 && pre.size() < window; --i) {
    if (!std::isfinite(errors[i - 1])) continue;
    if (inExcluded(stamps[i - 1])) {
      ++r.excluded_frames;
      continue;
    }
    pre.push_back(errors[i - 1]);
  }
  r.pre_frames = pre.size();
  if (pre.size() < static_cast<std::size_t>(options.min_pre_frames)) {
    r.error = "recovery: only " + std::to_string(pre.size()) +
              " finite errors before the fault at t0=" + formatRoundTrip(fault.t0) + " (need " +
              std::to_string(options.min_pre_frames) + ")";
    return r;
  }
  double sum = 0.0;
  for (double e : pre) sum += e;
  r.pre_mean = sum / static_cast<double>(pre.size());
  double var = 0.0;
  for (double e : pre) var += (e - r.pre_mean) * (e - r.pre_mean);
  r.pre_std = std::sqrt(var / static_cast<double>(pre.size()));
  r.margin = std::max(options.k_sigma * r.pre_std, options.min_margin);
  r.envelope = r.pre_mean + r.margin;

  const std::size_t p = static_cast<std::size_t>(
      std::upper_bound(stamps.begin(), stamps.end(), fault.t1) - stamps.begin());
  r.post_frames = stamps.size() - p;
  const std::size_t hold = static_cast<std::size_t>(options.hold_frames);
  std::size_t run = 0;  // consecutive inside frames ending at k
  for (std::size_t k = p; k < stamps.size(); ++k) {
    const double limit = reference ? (*reference)[k] + r.margin : r.envelope;
    const bool inside = std::isfinite(errors[k]) && std::isfinite(limit) && errors[k] <= limit;
    run = inside ? run + 1 : 0;
    if (run == hold) {
      r.recovery_frames = static_cast<int>(k + 1 - hold - p);
      break;
    }
  }
  r.ok = true;
  return r;
}

}  // namespace

RecoveryResult recoveryFrames(const std::vector<double>& stamps, const std::vector<double>& errors,
                              const FaultWindow& fault, const RecoveryOptions& options,
                              const std::vector<FaultWindow>& excluded) {
  return recoveryImpl(stamps, errors, nullptr, fault, options, excluded);
}

RecoveryResult recoveryFramesAgainst(const std::vector<double>& stamps,
                                     const std::vector<double>& errors,
                                     const std::vector<double>& reference, const FaultWindow& fault,
                                     const RecoveryOptions& options,
                                     const std::vector<FaultWindow>& excluded) {
  return recoveryImpl(stamps, errors, &reference, fault, options, excluded);
}

std::vector<double> resampleNearest(const std::vector<double>& from_stamps,
                                    const std::vector<double>& from_values,
                                    const std::vector<double>& stamps, double tolerance) {
  std::vector<double> out(stamps.size(), std::numeric_limits<double>::quiet_NaN());
  if (from_stamps.size() != from_values.size() || from_stamps.empty()) return out;
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    const std::size_t best = nearestIndex(from_stamps, stamps[k]);
    if (std::abs(from_stamps[best] - stamps[k]) <= tolerance) out[k] = from_values[best];
  }
  return out;
}

bool parseFaultWindows(const std::string& text, std::vector<FaultWindow>* windows,
                       std::string* error) {
  windows->clear();
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos) {
      if (error != nullptr) *error = "fault window '" + item + "' is not t0:t1";
      return false;
    }
    const std::string a = item.substr(0, colon);
    const std::string b = item.substr(colon + 1);
    char* end_a = nullptr;
    char* end_b = nullptr;
    FaultWindow w;
    w.t0 = std::strtod(a.c_str(), &end_a);
    w.t1 = std::strtod(b.c_str(), &end_b);
    if (a.empty() || b.empty() || *end_a != '\0' || *end_b != '\0' || !std::isfinite(w.t0) ||
        !std::isfinite(w.t1)) {
      if (error != nullptr) *error = "fault window '" + item + "' has a bad number";
      return false;
    }
    if (w.t1 < w.t0) {
      if (error != nullptr) *error = "fault window '" + item + "' ends before it starts";
      return false;
    }
    windows->push_back(w);
  }
  if (windows->empty()) {
    if (error != nullptr) *error = "no fault window in '" + text + "'";
    return false;
  }
  return true;
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
