#include "dynamic_fusion_slam/core/eval/rpe.h"

#include <cmath>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double mean(const std::vector<double>& v) {
  double sum = 0.0;
  std::size_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      sum += x;
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}
}  // namespace

std::string RpeOptions::validate() const {
  if (mode == RpeMode::Distance) {
    if (segment_lengths.empty()) return "segment_lengths is empty";
    for (double l : segment_lengths) {
      if (!(l > 0.0) || !std::isfinite(l)) return "segment lengths must be finite and > 0";
    }
  }
  if (mode == RpeMode::Frames && delta_frames < 1) return "delta_frames must be >= 1";
  if (step_frames < 1) return "step_frames must be >= 1";
  if (!(min_path_length >= 0.0) || !std::isfinite(min_path_length)) {
    return "min_path_length must be finite and >= 0";
  }
  return "";
}

std::vector<double> pathLengths(const Trajectory& trajectory) {
  std::vector<double> d(trajectory.size(), 0.0);
  for (std::size_t k = 1; k < trajectory.size(); ++k) {
    d[k] = d[k - 1] +
           (trajectory[k].pose.translation() - trajectory[k - 1].pose.translation()).norm();
  }
  return d;
}

Pose3 relativeError(const Pose3& gi, const Pose3& gj, const Pose3& pi, const Pose3& pj) {
  const Pose3 dg = gi.inverse(Eigen::Isometry) * gj;
  const Pose3 dp = pi.inverse(Eigen::Isometry) * pj;
  return dg.inverse(Eigen::Isometry) * dp;
}

RpeResult computeRpe(const Trajectory& gt, const Trajectory& est, const RpeOptions& options) {
  RpeResult r;
  const std::string bad = options.validate();
  if (!bad.empty()) {
    r.error = "RPE: invalid options: " + bad;
    return r;
  }
  if (gt.size() != est.size()) {
    r.error = "RPE: trajectories differ in length";
    return r;
  }
  if (gt.size() < 2) {
    r.error = "RPE: need at least 2 matched poses, got " + std::to_string(gt.size());
    return r;
  }
  const std::vector<double> dist = pathLengths(gt);
  const std::size_t n = gt.size();
  const std::size_t step = static_cast<std::size_t>(options.step_frames);
  std::vector<double> all_pct;
  std::vector<double> all_deg_m;

  auto addPair = [&](RpeSegment* seg, std::vector<double>* tm, std::vector<double>* tp,
                     std::vector<double>* rd, std::vector<double>* rdm, std::size_t i,
                     std::size_t j, double length) {
    const Pose3 e = relativeError(gt[i].pose, gt[j].pose, est[i].pose, est[j].pose);
    const double t_err = e.translation().norm();
    const double r_err = rotationAngle(e.linear()) * kRadToDeg;
    tm->push_back(t_err);
    rd->push_back(r_err);
    if (length > options.min_path_length) {
      tp->push_back(100.0 * t_err / length);
      rdm->push_back(r_err / length);
      all_pct.push_back(tp->back());
      all_deg_m.push_back(rdm->back());
    }
    ++seg->pairs;
  };
  auto finish = [&](RpeSegment* seg, const std::vector<double>& tm, const std::vector<double>& tp,
                    const std::vector<double>& rd, const std::vector<double>& rdm) {
    seg->translation_m = computeStats(tm);
    seg->translation_pct = computeStats(tp);
    seg->rotation_deg = computeStats(rd);
    seg->rotation_deg_per_m = computeStats(rdm);
  };

  if (options.mode == RpeMode::Distance) {
    for (double L : options.segment_lengths) {
      RpeSegment seg;
      seg.length = L;
      std::vector<double> tm, tp, rd, rdm;
      std::size_t j = 0;
      for (std::size_t i = 0; i < n; i += step) {
        if (j < i) j = i;
        while (j < n && dist[j] - dist[i] < L) ++j;
        if (j >= n) break;
        addPair(&seg, &tm, &tp, &rd, &rdm, i, j, L);
      }
      if (seg.pairs == 0) {
        r.skipped_lengths.push_back(L);
        continue;
      }
      finish(&seg, tm, tp, rd, rdm);
      r.segments.push_back(seg);
    }
  } else {
    const std::size_t delta = static_cast<std::size_t>(options.delta_frames);
    RpeSegment seg;
    std::vector<double> tm, tp, rd, rdm, lengths;
    for (std::size_t i = 0; i + delta < n; i += step) {
      const double length = dist[i + delta] - dist[i];
      lengths.push_back(length);
      addPair(&seg, &tm, &tp, &rd, &rdm, i, i + delta, length);
    }
    if (seg.pairs > 0) {
      seg.length = mean(lengths);
      finish(&seg, tm, tp, rd, rdm);
      r.segments.push_back(seg);
    }
  }
  if (r.segments.empty()) {
    r.error = options.mode == RpeMode::Distance
                  ? "RPE: the ground-truth path (" + std::to_string(dist.back()) +
                        " m) is shorter than every segment length"
                  : "RPE: fewer matched poses than delta_frames + 1";
    return r;
  }
  r.mean_translation_pct = mean(all_pct);
  r.mean_rotation_deg_per_m = mean(all_deg_m);
  r.ok = true;
  return r;
}

std::vector<double> localDriftSeries(const Trajectory& gt, const Trajectory& est, int window) {
  std::vector<double> out;
  if (gt.size() != est.size() || window < 1) return out;
  const std::size_t w = static_cast<std::size_t>(window);
  out.assign(gt.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t k = w; k < gt.size(); ++k) {
    out[k] = relativeError(gt[k - w].pose, gt[k].pose, est[k - w].pose, est[k].pose)
                 .translation()
                 .norm();
  }
  return out;
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
