#include "dynamic_fusion_slam/core/lidar/degeneracy.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

std::string DegeneracyOptions::validate() const {
  std::ostringstream s;
  if (!(degenerate_ratio > 0.0 && degenerate_ratio < well_ratio && well_ratio < 1.0)) {
    s << "need 0 < degenerate_ratio < well_ratio < 1; ";
  }
  if (!(degenerate_variance > 0.0)) s << "degenerate_variance must be > 0; ";
  if (!(min_residual_sigma > 0.0)) s << "min_residual_sigma must be > 0; ";
  if (!(variance_scale_translation >= 1.0) || !std::isfinite(variance_scale_translation) ||
      !(variance_scale_rotation >= 1.0) || !std::isfinite(variance_scale_rotation)) {
    s << "variance scales must be finite and >= 1; ";
  }
  if (!(floor_translation_sigma >= 0.0) || !(floor_rotation_sigma >= 0.0)) {
    s << "covariance floors must be >= 0; ";
  }
  if (!(partial_variance_exponent >= 0.0) || !std::isfinite(partial_variance_exponent)) {
    s << "partial_variance_exponent must be finite and >= 0; ";
  }
  return s.str();
}

DegeneracyAnalysis analyseHessian(const Mat6& H_in, double L, const DegeneracyOptions& opt) {
  DegeneracyAnalysis a;
  a.length_scale = (std::isfinite(L) && L > 1e-3) ? L : 1.0;
  const Mat6 H = 0.5 * (H_in + H_in.transpose());
  if (!H.allFinite()) {
    a.degenerate.fill(true);
    a.degenerate_count = 6;
    a.degeneracy = 1.0;
    a.projector.setZero();
    return a;
  }
  Vec6 dvec;
  dvec << 1, 1, 1, 1.0 / a.length_scale, 1.0 / a.length_scale, 1.0 / a.length_scale;
  const Mat6 D = dvec.asDiagonal();
  const Mat6 Hn = D * H * D;
  Eigen::SelfAdjointEigenSolver<Mat6> es(Hn);
  const Vec6 ev = es.eigenvalues();
  a.eigenvectors = es.eigenvectors();
  const double lmax = std::max(ev(5), 0.0);
  Mat6 Pn = Mat6::Zero();
  for (int i = 0; i < 6; ++i) {
    a.eigenvalues[i] = ev(i);
    a.degenerate[i] = !(lmax > 0.0) || ev(i) < opt.degenerate_ratio * lmax;
    if (a.degenerate[i]) {
      ++a.degenerate_count;
    } else {
      Pn += a.eigenvectors.col(i) * a.eigenvectors.col(i).transpose();
    }
  }
  // Projector in physical coordinates: x = D x_n  =>  P = D Pn D^-1.
  a.projector = D * Pn * D.inverse();

  const double ratio = lmax > 0.0 ? std::max(ev(0), 0.0) / lmax : 0.0;
  if (ratio >= opt.well_ratio) {
    a.degeneracy = 0.0;
  } else if (ratio <= opt.degenerate_ratio) {
    a.degeneracy = 1.0;
  } else {
    a.degeneracy = std::log(opt.well_ratio / ratio) / std::log(opt.well_ratio / opt.degenerate_ratio);
  }
  if (a.degeneracy > 0.0) {
    // Translational information with the rotation re-optimised (Schur complement).
    const Mat3 Htt = H.topLeftCorner<3, 3>();
    const Mat3 Htr = H.topRightCorner<3, 3>();
    Mat3 Hrr = H.bottomRightCorner<3, 3>();
    Hrr += Mat3::Identity() * (1e-9 * std::max(Hrr.trace(), 1e-12));
    const Mat3 S = Htt - Htr * Hrr.ldlt().solve(Htr.transpose());
    Eigen::SelfAdjointEigenSolver<Mat3> et(0.5 * (S + S.transpose()));
    a.degenerate_direction = et.eigenvectors().col(0).normalized();
    if (a.degenerate_direction.cwiseAbs().maxCoeff() > 0.0) {
      // Sign convention: largest component positive (the axis, not an arrow).
      int imax;
      a.degenerate_direction.cwiseAbs().maxCoeff(&imax);
      if (a.degenerate_direction(imax) < 0) a.degenerate_direction = -a.degenerate_direction;
    }
  }
  return a;
}

Mat6 covarianceFromHessian(const DegeneracyAnalysis& a, double residual_sigma, const DegeneracyOptions& opt) {
  const double sigma = std::isfinite(residual_sigma) ? std::max(residual_sigma, opt.min_residual_sigma)
                                                      : opt.min_residual_sigma;
  const double s2 = sigma * sigma;
  const double min_info = 1.0 / opt.degenerate_variance;
  Vec6 var;
  for (int i = 0; i < 6; ++i) {
    double info = std::max(a.eigenvalues[i], 0.0) / s2;
    if (a.degenerate[i]) info = std::min(info, min_info);
    info = std::max(info, min_info);
    var(i) = 1.0 / info;
  }
  const Mat6 Sn = a.eigenvectors * var.asDiagonal() * a.eigenvectors.transpose();
  Vec6 dvec;
  const double L = a.length_scale;
  const double kt = std::sqrt(opt.variance_scale_translation), kr = std::sqrt(opt.variance_scale_rotation);
  dvec << kt, kt, kt, kr / L, kr / L, kr / L;  // the scales and the normalisation in one
  const Mat6 D = dvec.asDiagonal();
  Mat6 S = D * Sn * D;
  const Vec3 dir = a.degenerate_direction;
  if (a.degeneracy > 0.0 && a.degeneracy < 1.0 && opt.partial_variance_exponent > 0.0 && dir.norm() > 0.5) {
    // Partial degeneracy: the variance along the flagged direction times
    // (well_ratio / ratio)^exponent = (well_ratio / degenerate_ratio)^(exponent * measure).
    const Vec3 u = dir.normalized();
    const double f = std::pow(opt.well_ratio / opt.degenerate_ratio, opt.partial_variance_exponent * a.degeneracy);
    const double v = u.dot(S.topLeftCorner<3, 3>() * u);
    S.topLeftCorner<3, 3>() += ((f - 1.0) * v) * (u * u.transpose());
  }
  S.topLeftCorner<3, 3>() += Mat3::Identity() * opt.floor_translation_sigma * opt.floor_translation_sigma;
  S.bottomRightCorner<3, 3>() += Mat3::Identity() * opt.floor_rotation_sigma * opt.floor_rotation_sigma;
  return 0.5 * (S + S.transpose());
}

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
