#include "dynamic_fusion_slam/core/visual/motion_estimator.h"

#include "dynamic_fusion_slam/core/visual/image_quality.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <limits>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

std::string MotionEstimatorOptions::validate() const {
  std::ostringstream os;
  if (min_correspondences < 6) os << "min_correspondences must be >= 6; ";
  if (!(ransac_threshold_px > 0.0)) os << "ransac_threshold_px must be > 0; ";
  if (ransac_iterations < 1) os << "ransac_iterations must be >= 1; ";
  if (!(ransac_confidence > 0.0 && ransac_confidence < 1.0))
    os << "ransac_confidence must be in (0,1); ";
  if (!(reprojection_threshold_px > 0.0)) os << "reprojection_threshold_px must be > 0; ";
  if (refinement_rounds < 1) os << "refinement_rounds must be >= 1; ";
  if (!(huber_delta_px > 0.0)) os << "huber_delta_px must be > 0; ";
  if (max_solver_iterations < 1) os << "max_solver_iterations must be >= 1; ";
  if (!(min_pixel_sigma > 0.0)) os << "min_pixel_sigma must be > 0; ";
  if (min_inliers < 6) os << "min_inliers must be >= 6; ";
  if (!(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0))
    os << "min_inlier_ratio must be in [0,1]; ";
  if (!(min_inlier_coverage >= 0.0 && min_inlier_coverage <= 1.0))
    os << "min_inlier_coverage must be in [0,1]; ";
  if (coverage_rows < 1 || coverage_cols < 1) os << "coverage grid must be >= 1x1; ";
  if (!(max_condition >= 1.0)) os << "max_condition must be >= 1; ";
  if (!(weak_direction_weight > 0.0 && weak_direction_weight <= 1.0))
    os << "weak_direction_weight must be in (0,1]; ";
  return os.str();
}

namespace {

/// Residual of one observation for the right perturbation (rho, phi) of T_ref_cur:
/// X_cur = Exp(-phi) (Z - rho), Z the point in the current frame under the linearisation pose.
struct ReprojectionResidual {
  /// @p weak unit direction whose residual component is scaled by @p w (zero: none).
  ReprojectionResidual(const Vec3& z, const cv::Point2f& uv, const PinholeIntrinsics& K,
                       const Eigen::Vector2d& weak = Eigen::Vector2d::Zero(), double w = 1.0)
      : z_(z), u_(uv.x), v_(uv.y), fx_(K.fx), fy_(K.fy), cx_(K.cx), cy_(K.cy), ex_(weak.x()),
        ey_(weak.y()), k_(1.0 - w) {}

  template <typename T>
  bool operator()(const T* const d, T* r) const {
    const T y[3] = {T(z_.x()) - d[0], T(z_.y()) - d[1], T(z_.z()) - d[2]};
    const T mphi[3] = {-d[3], -d[4], -d[5]};
    T x[3];
    ceres::AngleAxisRotatePoint(mphi, y, x);
    if (x[2] <= T(1e-6)) return false;
    r[0] = T(fx_) * x[0] / x[2] + T(cx_) - T(u_);
    r[1] = T(fy_) * x[1] / x[2] + T(cy_) - T(v_);
    const T along = T(k_) * (T(ex_) * r[0] + T(ey_) * r[1]);
    r[0] -= along * T(ex_);
    r[1] -= along * T(ey_);
    return true;
  }

  Vec3 z_;
  double u_, v_, fx_, fy_, cx_, cy_, ex_, ey_, k_;
};

Pose3 perturbRight(const Pose3& T, const double* d) {
  Pose3 D = Pose3::Identity();
  const Vec3 phi(d[3], d[4], d[5]);
  const double a = phi.norm();
  if (a > 1e-12) D.linear() = Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
  D.translation() = Vec3(d[0], d[1], d[2]);
  return T * D;
}

/// Reprojection error [px] of every correspondence under T_ref_cur (inf behind the camera).
std::vector<double> reprojectionErrors(const std::vector<Vec3>& pts,
                                       const std::vector<cv::Point2f>& px,
                                       const PinholeIntrinsics& K, const Pose3& T_ref_cur) {
  const Pose3 T_cur_ref = T_ref_cur.inverse();
  std::vector<double> e(pts.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3 z = T_cur_ref * pts[i];
    if (z.z() <= 1e-6) continue;
    const cv::Point2d p = K.project(z);
    e[i] = std::hypot(p.x - px[i].x, p.y - px[i].y);
  }
  return e;
}

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

Mat6 transformCovariance(const Mat6& cov, const Pose3& T_bc) {
  Mat6 A = Mat6::Zero();
  const Mat3 R = T_bc.linear();
  A.block<3, 3>(0, 0) = R;
  A.block<3, 3>(0, 3) = skew(T_bc.translation()) * R;
  A.block<3, 3>(3, 3) = R;
  return A * cov * A.transpose();
}

MotionEstimate MotionEstimator::estimate(const std::vector<Vec3>& points_ref,
                                         const std::vector<cv::Point2f>& pixels_cur,
                                         const PinholeIntrinsics& K,
                                         const Pose3& T_ref_cur_guess,
                                         const std::vector<Mat3>* point_cov_ref,
                                         const std::vector<Eigen::Vector2d>* weak_dir_cur) const {
  MotionEstimate est;
  const std::size_t n_all = points_ref.size();
  est.inliers.assign(n_all, false);
  est.errors_px.assign(n_all, std::numeric_limits<double>::infinity());
  if (pixels_cur.size() != n_all) {
    est.reason = "points and pixels differ in number";
    return est;
  }
  // Keep only finite correspondences with positive depth.
  std::vector<std::size_t> idx;
  std::vector<Vec3> pts;
  std::vector<cv::Point2f> px;
  const bool with_cov = point_cov_ref != nullptr && point_cov_ref->size() == n_all;
  const bool with_weak = weak_dir_cur != nullptr && weak_dir_cur->size() == n_all;
  const double ww = options_.weak_direction_weight;
  auto weakOf = [&](int i) {
    return with_weak ? (*weak_dir_cur)[idx[static_cast<std::size_t>(i)]] : Eigen::Vector2d::Zero();
  };
  for (std::size_t i = 0; i < n_all; ++i) {
    if (!points_ref[i].allFinite() || points_ref[i].z() <= 0.0 ||
        !std::isfinite(pixels_cur[i].x) || !std::isfinite(pixels_cur[i].y))
      continue;
    idx.push_back(i);
    pts.push_back(points_ref[i]);
    px.push_back(pixels_cur[i]);
  }
  const int n = static_cast<int>(pts.size());
  if (n < options_.min_correspondences) {
    std::ostringstream os;
    os << "too few 3D-2D correspondences (" << n << " < " << options_.min_correspondences << ")";
    est.reason = os.str();
    return est;
  }

  // PnP RANSAC (OpenCV gives T_cur_ref).
  std::vector<cv::Point3f> obj(n);
  for (int i = 0; i < n; ++i)
    obj[i] = cv::Point3f(static_cast<float>(pts[i].x()), static_cast<float>(pts[i].y()),
                         static_cast<float>(pts[i].z()));
  const cv::Mat Kc = (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  const Pose3 guess_cur_ref = T_ref_cur_guess.inverse();
  cv::Mat R(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = guess_cur_ref.linear()(r, c);
  cv::Mat rvec, tvec = (cv::Mat_<double>(3, 1) << guess_cur_ref.translation().x(),
                        guess_cur_ref.translation().y(), guess_cur_ref.translation().z());
  cv::Rodrigues(R, rvec);
  std::vector<int> ransac_inliers;
  bool ok = false;
  try {
    ok = cv::solvePnPRansac(obj, px, Kc, cv::noArray(), rvec, tvec, true,
                            options_.ransac_iterations,
                            static_cast<float>(options_.ransac_threshold_px),
                            options_.ransac_confidence, ransac_inliers, cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok || static_cast<int>(ransac_inliers.size()) < options_.min_correspondences / 2 ||
      !cv::checkRange(rvec) || !cv::checkRange(tvec)) {
    est.reason = "PnP RANSAC found no consistent pose";
    return est;
  }
  cv::Rodrigues(rvec, R);
  Pose3 T_cur_ref = Pose3::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T_cur_ref.linear()(r, c) = R.at<double>(r, c);
    T_cur_ref.translation()(r) = tvec.at<double>(r);
  }
  Pose3 T = T_cur_ref.inverse();  // T_ref_cur

  // Refinement rounds: reprojection test on every feature, robust refinement on the inliers.
  std::vector<double> err = reprojectionErrors(pts, px, K, T);
  std::vector<bool> in(n, false);
  for (int round = 0; round < options_.refinement_rounds; ++round) {
    int n_in = 0;
    for (int i = 0; i < n; ++i) {
      // The first round refines on a looser set (the robust loss copes with it); later rounds
      // apply the strict per-feature reprojection test.
      const double thr = round == 0 ? 2.0 * std::max(options_.ransac_threshold_px,
                                                     options_.reprojection_threshold_px)
                                    : options_.reprojection_threshold_px;
      in[i] = err[i] < thr;
      n_in += in[i] ? 1 : 0;
    }
    if (n_in < 6) break;
    const Pose3 T_cr = T.inverse();
    double d[6] = {0, 0, 0, 0, 0, 0};
    ceres::Problem::Options popt;
    ceres::Problem problem(popt);
    for (int i = 0; i < n; ++i) {
      if (!in[i]) continue;
      auto* cost = new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, 6>(
          new ReprojectionResidual(T_cr * pts[i], px[i], K, weakOf(i), ww));
      problem.AddResidualBlock(cost, new ceres::HuberLoss(options_.huber_delta_px), d);
    }
    ceres::Solver::Options sopt;
    sopt.linear_solver_type = ceres::DENSE_QR;
    sopt.max_num_iterations = options_.max_solver_iterations;
    sopt.logging_type = ceres::SILENT;
    sopt.minimizer_progress_to_stdout = false;
    sopt.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(sopt, &problem, &summary);
    bool finite = true;
    for (double v : d) finite = finite && std::isfinite(v);
    if (finite && summary.IsSolutionUsable()) T = perturbRight(T, d);
    err = reprojectionErrors(pts, px, K, T);
  }
  int n_in = 0;
  double ss = 0.0;
  for (int i = 0; i < n; ++i) {
    in[i] = err[i] < options_.reprojection_threshold_px;
    if (in[i]) {
      ++n_in;
      ss += err[i] * err[i];
    }
  }
  est.solved = true;
  est.T_ref_cur = T;
  for (int i = 0; i < n; ++i) {
    est.inliers[idx[i]] = in[i];
    est.errors_px[idx[i]] = err[i];
  }
  est.inlier_count = n_in;
  est.inlier_ratio = static_cast<double>(n_in) / n;
  est.residual_rms_px = n_in > 0 ? std::sqrt(ss / n_in) : 0.0;
  std::vector<cv::Point2f> in_px;
  for (int i = 0; i < n; ++i)
    if (in[i]) in_px.push_back(px[i]);
  est.inlier_coverage = featureCoverage(in_px, cv::Size(K.width, K.height), options_.coverage_rows,
                                        options_.coverage_cols);

  // Information sum J^T W J at the solution (analytic Jacobian of the residual above at d = 0)
  // with W = (sigma0^2 I + J_p S J_p^T)^-1: nominal pixel noise plus the point's own
  // uncertainty S (if given); then scaled by the variance factor max(1, chi^2 / dof) so that
  // larger residuals than modelled widen the covariance.
  const int dof = 2 * n_in - 6;
  est.sigma_px = dof > 0 ? std::sqrt(ss / dof) : 0.0;
  const double sigma2 = options_.min_pixel_sigma * options_.min_pixel_sigma;
  double chi2 = 0.0;
  Mat6 H = Mat6::Zero();
  Mat6 H_geometry = Mat6::Zero();  // the same without the weak directions: the scene's geometry
  const Pose3 T_cr = T.inverse();
  const Mat3 R_cr = T_cr.linear();
  for (int i = 0; i < n; ++i) {
    if (!in[i]) continue;
    const Vec3 z = T_cr * pts[i];
    const double iz = 1.0 / z.z();
    Eigen::Matrix<double, 2, 3> Jp;
    Jp << K.fx * iz, 0.0, -K.fx * z.x() * iz * iz, 0.0, K.fy * iz, -K.fy * z.y() * iz * iz;
    Eigen::Matrix<double, 3, 6> Jx;
    Jx.block<3, 3>(0, 0) = -Mat3::Identity();
    Jx.block<3, 3>(0, 3) = skew(z);
    const Eigen::Matrix<double, 2, 6> J = Jp * Jx;
    Eigen::Matrix2d C = sigma2 * Eigen::Matrix2d::Identity();
    if (with_cov) {
      const Eigen::Matrix<double, 2, 3> Jpt = Jp * R_cr;
      C += Jpt * (*point_cov_ref)[idx[i]] * Jpt.transpose();
    }
    // The scene's geometry without the weak directions; the refinement's noise model with them.
    const Eigen::Matrix2d W_geometry = C.inverse();
    H_geometry += J.transpose() * W_geometry * J;
    const Eigen::Vector2d e = weakOf(i);
    const Eigen::Matrix2d W =
        e.squaredNorm() > 0.0
            ? Eigen::Matrix2d((C + (1.0 / (ww * ww) - 1.0) * sigma2 * e * e.transpose()).inverse())
            : W_geometry;
    H += J.transpose() * W * J;
    const cv::Point2d pr = K.project(z);
    const Eigen::Vector2d r(pr.x - px[i].x, pr.y - px[i].y);
    chi2 += r.dot(W * r);
  }
  const double factor = dof > 0 ? std::max(1.0, chi2 / dof) : 1.0;
  H /= factor;
  est.information = H;
  Eigen::SelfAdjointEigenSolver<Mat6> es(est.information);
  for (int i = 0; i < 6; ++i) est.hessian_eigenvalues[i] = es.eigenvalues()(i);

  std::ostringstream why;
  if (n_in < options_.min_inliers)
    why << "too few inliers (" << n_in << " < " << options_.min_inliers << "); ";
  if (est.inlier_ratio < options_.min_inlier_ratio)
    why << "inlier ratio " << est.inlier_ratio << " below " << options_.min_inlier_ratio << "; ";
  if (est.inlier_coverage < options_.min_inlier_coverage)
    why << "inliers cover " << est.inlier_coverage << " of the image (< "
        << options_.min_inlier_coverage << "); ";
  if (n_in >= 6 && es.eigenvalues()(0) > 0.0) {
    const Mat3 Htt = H.block<3, 3>(0, 0), Htr = H.block<3, 3>(0, 3), Hrr = H.block<3, 3>(3, 3);
    const Mat3 St = Htt - Htr * Hrr.ldlt().solve(Htr.transpose());
    const Mat3 Sr = Hrr - Htr.transpose() * Htt.ldlt().solve(Htr);
    Eigen::SelfAdjointEigenSolver<Mat3> et(St), er(Sr);
    const double tmin = std::max(et.eigenvalues()(0), 1e-300);
    const double rmin = std::max(er.eigenvalues()(0), 1e-300);
    const double ct = et.eigenvalues()(2) / tmin, cr = er.eigenvalues()(2) / rmin;
    est.condition = std::max(ct, cr);
    // Degeneracy is the landmarks' geometry (few, or all in a line), without the weak
    // directions: those are a noise model already in the covariance, and as a degeneracy the
    // fusion widened the same direction again and the stereo lost its forward information:
    // bench_fusion corridor adaptive 0.088 -> 0.078 m, outdoor_park IMU+stereo 0.193 -> 0.141).
    const Mat3 Gtt = H_geometry.block<3, 3>(0, 0), Gtr = H_geometry.block<3, 3>(0, 3),
               Grr = H_geometry.block<3, 3>(3, 3);
    Eigen::SelfAdjointEigenSolver<Mat3> eg(Mat3(Gtt - Gtr * Grr.ldlt().solve(Gtr.transpose())));
    const double gmin = std::max(eg.eigenvalues()(0), 1e-300);
    const double gmax = std::max(eg.eigenvalues()(2), gmin);
    est.degeneracy = std::min(1.0, std::max(0.0, 1.0 - std::sqrt(gmin / gmax)));
    est.degenerate_direction = eg.eigenvectors().col(0).normalized();
    est.covariance = est.information.ldlt().solve(Mat6::Identity());
    est.covariance = 0.5 * (est.covariance + est.covariance.transpose());
    if (!(est.condition <= options_.max_condition))
      why << "ill-conditioned (condition " << est.condition << " > " << options_.max_condition
          << "); ";
    if (!est.covariance.allFinite()) why << "covariance not finite; ";
  } else {
    est.condition = std::numeric_limits<double>::infinity();
    est.degeneracy = 1.0;
    why << "singular Hessian; ";
  }
  est.reason = why.str();
  est.well_conditioned = est.reason.empty();
  return est;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
