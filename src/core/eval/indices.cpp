#include "dynamic_fusion_slam/core/eval/indices.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

double positionNees(const Vec3& error, const Mat3& covariance) {
  if (!covariance.allFinite() || !error.allFinite()) {
    return std::numeric_limits<double>::infinity();
  }
  const Eigen::LLT<Mat3> llt(covariance);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  // Also reject a numerically singular factor (LLT succeeds on tiny positive pivots).
  const Mat3 L = llt.matrixL();
  const double max_diag = L.diagonal().maxCoeff();
  if (!(L.diagonal().minCoeff() > 1e-12 * max_diag)) {
    return std::numeric_limits<double>::infinity();
  }
  const Vec3 z = llt.matrixL().solve(error);
  return z.squaredNorm();
}

std::string IciOptions::validate() const {
  if (!(nees_threshold > 0.0) || !std::isfinite(nees_threshold)) {
    return "nees_threshold must be finite and > 0";
  }
  if (!(stamp_tolerance >= 0.0) || !std::isfinite(stamp_tolerance)) {
    return "stamp_tolerance must be finite and >= 0";
  }
  return "";
}

IciResult computeIci(const Trajectory& gt, const Trajectory& est,
                     const std::vector<double>& est_stamps,
                     const std::vector<StampedCovariance>& covariances, const Alignment& alignment,
                     const IciOptions& options) {
  IciResult r;
  const std::string bad = options.validate();
  if (!bad.empty()) {
    r.error = "ICI: invalid options: " + bad;
    return r;
  }
  if (gt.size() != est.size() || est.size() != est_stamps.size()) {
    r.error = "ICI: inputs differ in length";
    return r;
  }
  if (!alignment.ok) {
    r.error = "ICI: alignment failed: " + alignment.error;
    return r;
  }
  std::vector<double> cov_stamps(covariances.size());
  for (std::size_t i = 0; i < covariances.size(); ++i) cov_stamps[i] = covariances[i].t;
  const Mat3 sR = alignment.scale * alignment.rotation;
  double nees_sum = 0.0;
  std::size_t nees_n = 0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const double t = est_stamps[k];
    const auto it = std::lower_bound(cov_stamps.begin(), cov_stamps.end(), t);
    std::size_t best = covariances.size();
    double best_dt = std::numeric_limits<double>::infinity();
    if (it != cov_stamps.end()) {
      best = static_cast<std::size_t>(it - cov_stamps.begin());
      best_dt = std::abs(*it - t);
    }
    if (it != cov_stamps.begin()) {
      const std::size_t lo = static_cast<std::size_t>(it - cov_stamps.begin()) - 1;
      if (std::abs(cov_stamps[lo] - t) < best_dt) {
        best = lo;
        best_dt = std::abs(cov_stamps[lo] - t);
      }
    }
    if (best == covariances.size() || best_dt > options.stamp_tolerance) {
      ++r.without_covariance;
      continue;
    }
    const Vec3 e = gt[k].pose.translation() - alignment.apply(Vec3(est[k].pose.translation()));
    const Mat3 cov = sR * covariances[best].covariance * sR.transpose();
    const double nees = positionNees(e, cov);
    ++r.evaluated;
    if (!std::isfinite(nees)) {
      ++r.not_positive_definite;
      continue;
    }
    nees_sum += nees;
    ++nees_n;
    if (nees <= options.nees_threshold) ++r.consistent;
  }
  if (r.evaluated == 0) {
    r.error = "ICI: no matched pose has a covariance within " +
              std::to_string(options.stamp_tolerance) + " s of its stamp";
    return r;
  }
  r.ici = static_cast<double>(r.consistent) / static_cast<double>(r.evaluated);
  r.mean_nees = nees_n > 0 ? nees_sum / static_cast<double>(nees_n) : 0.0;
  r.ok = true;
  return r;
}

double computeAti(double tracking_rate, double ate_rmse, double path_length) {
  if (!std::isfinite(tracking_rate) || !std::isfinite(ate_rmse) || !std::isfinite(path_length) ||
      !(path_length > 0.0)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const double d_ref = 0.01 * path_length;
  return tracking_rate * std::exp(-ate_rmse / d_ref);
}

double computeFts(const std::vector<FaultOutcome>& faults, int horizon) {
  if (faults.empty() || horizon < 1) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (const FaultOutcome& f : faults) {
    if (f.recovery_frames < 0) continue;  // never recovered: scores 0
    const double rec = static_cast<double>(std::min(f.recovery_frames, horizon));
    const double tr = std::min(1.0, std::max(0.0, f.tracking_rate_within));
    sum += tr * (1.0 - rec / static_cast<double>(horizon));
  }
  return sum / static_cast<double>(faults.size());
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
