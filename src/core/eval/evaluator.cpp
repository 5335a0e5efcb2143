#include "dynamic_fusion_slam/core/eval/evaluator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

std::string EvaluationOptions::validate() const {
  std::string bad = association.validate();
  if (!bad.empty()) return "association: " + bad;
  bad = rpe.validate();
  if (!bad.empty()) return "rpe: " + bad;
  if (!(gap_threshold > 0.0) || !std::isfinite(gap_threshold)) {
    return "gap_threshold must be finite and > 0";
  }
  if (std::isnan(span_begin) || std::isnan(span_end) || !(span_end > span_begin)) {
    return "span_end must be greater than span_begin";
  }
  bad = recovery.validate();
  if (!bad.empty()) return "recovery: " + bad;
  if (drift_window_frames < 1) return "drift_window_frames must be >= 1";
  if (fts_horizon_frames < 1) return "fts_horizon_frames must be >= 1";
  bad = ici.validate();
  if (!bad.empty()) return "ici: " + bad;
  return "";
}

namespace {

double medianInterval(const Trajectory& t) {
  if (t.size() < 2) return 0.0;
  std::vector<double> d(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) d[i - 1] = t[i].t - t[i - 1].t;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

double pathLengthInSpan(const Trajectory& gt, double begin, double end) {
  double length = 0.0;
  const StampedPose* prev = nullptr;
  for (const StampedPose& p : gt) {
    if (p.t < begin || p.t > end) continue;
    if (prev != nullptr) length += (p.pose.translation() - prev->pose.translation()).norm();
    prev = &p;
  }
  return length;
}

}  // namespace

EvaluationReport evaluate(const Trajectory& gt, const Trajectory& est,
                          const std::vector<FaultWindow>& faults,
                          const std::vector<StampedCovariance>* covariances,
                          const EvaluationOptions& options, const DriftSeries* control) {
  EvaluationReport rep;
  rep.gt_poses = gt.size();
  rep.est_poses = est.size();
  rep.alignment_mode = options.alignment;
  rep.ati = std::numeric_limits<double>::quiet_NaN();
  rep.fts = std::numeric_limits<double>::quiet_NaN();
  const std::string bad = options.validate();
  if (!bad.empty()) {
    rep.error = "invalid evaluation options: " + bad;
    return rep;
  }
  const Association assoc = associate(gt, est, options.association);
  if (!assoc.ok) {
    rep.error = assoc.error;
    return rep;
  }
  rep.matched = assoc.est.size();
  rep.unmatched = assoc.unmatched;
  rep.alignment = alignTrajectories(assoc.gt, assoc.est, options.alignment);
  if (!rep.alignment.ok) {
    rep.error = rep.alignment.error;
    return rep;
  }
  if (rep.alignment.degenerate) {
    rep.warnings.push_back("alignment degenerate: matched positions are (nearly) collinear");
  }
  rep.ate = computeAte(assoc.gt, assoc.est, rep.alignment);
  if (!rep.ate.ok) {
    rep.error = rep.ate.error;
    return rep;
  }
  const Trajectory aligned = applyAlignment(rep.alignment, assoc.est);
  rep.rpe = computeRpe(assoc.gt, aligned, options.rpe);
  if (!rep.rpe.ok) rep.warnings.push_back(rep.rpe.error);

  TrackingOptions topt;
  topt.max_dt = options.association.max_dt;
  topt.time_offset = options.association.time_offset;
  topt.gap_threshold = options.gap_threshold;
  topt.t_begin = options.span_begin;
  topt.t_end = options.span_end;
  const std::vector<double> gt_stamps = stampsOf(gt);
  const std::vector<double> est_stamps = stampsOf(est);
  rep.tracking = trackingRate(gt_stamps, est_stamps, {}, topt);
  if (!rep.tracking.ok) {
    rep.warnings.push_back(rep.tracking.error);
  } else {
    rep.path_length = pathLengthInSpan(gt, rep.tracking.span_begin, rep.tracking.span_end);
    rep.ati = computeAti(rep.tracking.rate, rep.ate.translation.rmse, rep.path_length);
    if (std::isnan(rep.ati)) {
      rep.warnings.push_back("ATI undefined: the ground truth does not move in the span");
    }
  }

  rep.frame_period = medianInterval(assoc.est);
  if (!faults.empty()) {
    rep.drift.stamps = stampsOf(assoc.est);
    rep.drift.values = localDriftSeries(assoc.gt, aligned, options.drift_window_frames);
    const std::vector<double>& stamps = rep.drift.stamps;
    std::vector<double> reference;
    if (control != nullptr) {
      reference = resampleNearest(control->stamps, control->values, stamps, 0.5 * rep.frame_period);
    }
    // Recoveries in the order of the faults' starts. The reference of a fault leaves out the
    // other faults, widened by the drift window (a frame's drift looks back over it), and an
    // earlier fault also until it recovered (every later frame when it never did).
    const double look_back = options.drift_window_frames * rep.frame_period;
    std::vector<std::size_t> order(faults.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&faults](std::size_t a, std::size_t b) { return faults[a].t0 < faults[b].t0; });
    auto excludedFor = [&](std::size_t i, const std::vector<RecoveryResult>& recoveries,
                           const std::vector<bool>& done) {
      std::vector<FaultWindow> others;
      for (std::size_t j = 0; j < faults.size(); ++j) {
        if (j == i) continue;
        double end = faults[j].t1 + look_back;
        if (done[j]) {
          const RecoveryResult& rj = recoveries[j];
          end = rj.ok && rj.recovery_frames >= 0 ? end + rj.recovery_frames * rep.frame_period
                                                 : std::numeric_limits<double>::infinity();
        }
        others.push_back({faults[j].t0, end});
      }
      return others;
    };
    std::vector<RecoveryResult> recoveries(faults.size()), against(faults.size());
    std::vector<bool> done(faults.size(), false);
    for (std::size_t i : order) {
      recoveries[i] =
          recoveryFrames(stamps, rep.drift.values, faults[i], options.recovery, excludedFor(i, recoveries, done));
      if (control != nullptr) {
        against[i] = recoveryFramesAgainst(stamps, rep.drift.values, reference, faults[i], options.recovery,
                                           excludedFor(i, against, done));
      }
      done[i] = true;
    }
    std::vector<FaultOutcome> outcomes;
    for (std::size_t i = 0; i < faults.size(); ++i) {
      const FaultWindow& w = faults[i];
      FaultReport fr;
      fr.window = w;
      fr.recovery = recoveries[i];
      if (!fr.recovery.ok) rep.warnings.push_back(fr.recovery.error);
      if (control != nullptr) {
        fr.has_control = true;
        fr.recovery_vs_control = against[i];
        if (!against[i].ok) rep.warnings.push_back("against the control: " + against[i].error);
      }
      TrackingOptions wopt = topt;
      wopt.t_begin = w.t0;
      wopt.t_end = w.t1 + options.fts_horizon_frames * rep.frame_period;
      fr.tracking_within = trackingRate(gt_stamps, est_stamps, {}, wopt);
      if (!fr.tracking_within.ok) rep.warnings.push_back(fr.tracking_within.error);
      FaultOutcome o;
      o.tracking_rate_within = fr.tracking_within.ok ? fr.tracking_within.rate : 0.0;
      o.recovery_frames = fr.recovery.ok ? fr.recovery.recovery_frames : -1;
      outcomes.push_back(o);
      rep.faults.push_back(fr);
    }
    rep.fts = computeFts(outcomes, options.fts_horizon_frames);
  }

  if (covariances != nullptr) {
    rep.has_ici = true;
    std::vector<double> own_stamps(assoc.est_index.size());
    for (std::size_t k = 0; k < own_stamps.size(); ++k) own_stamps[k] = est[assoc.est_index[k]].t;
    rep.ici = computeIci(assoc.gt, assoc.est, own_stamps, *covariances, rep.alignment, options.ici);
    if (!rep.ici.ok) rep.warnings.push_back(rep.ici.error);
  }
  rep.ok = true;
  return rep;
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
