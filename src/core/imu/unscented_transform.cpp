#include "dynamic_fusion_slam/core/imu/unscented_transform.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {

namespace {
void setWhy(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
}
}  // namespace

std::string UnscentedOptions::validate() const {
  std::ostringstream err;
  if (!(alpha > 0.0 && alpha <= 1.0)) err << "alpha must be in (0, 1] (is " << alpha << "); ";
  if (!(beta >= 0.0) || !std::isfinite(beta)) err << "beta must be finite and >= 0; ";
  if (!std::isfinite(kappa)) err << "kappa must be finite; ";
  if (!(psd_tolerance >= 0.0) || !std::isfinite(psd_tolerance)) err << "psd_tolerance must be >= 0; ";
  return err.str();
}

bool covarianceSqrt(const Eigen::MatrixXd& P, double psd_tolerance, Eigen::MatrixXd* S,
                    bool* semidefinite) {
  if (semidefinite != nullptr) *semidefinite = false;
  if (P.rows() != P.cols() || P.rows() == 0 || !P.allFinite()) return false;
  const double scale = P.cwiseAbs().maxCoeff();
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-6 * std::max(scale, 1e-300)) return false;
  const Eigen::MatrixXd Ps = 0.5 * (P + P.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt(Ps);
  if (llt.info() == Eigen::Success) {
    *S = llt.matrixL();
    if (S->allFinite()) return true;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Ps);
  if (es.info() != Eigen::Success) return false;
  const Eigen::VectorXd ev = es.eigenvalues();
  const double max_ev = ev.cwiseAbs().maxCoeff();
  if (ev.minCoeff() < -psd_tolerance * max_ev) return false;
  *S = es.eigenvectors() * ev.cwiseMax(0.0).cwiseSqrt().asDiagonal();
  if (semidefinite != nullptr) *semidefinite = true;
  return S->allFinite();
}

bool makeSigmaPoints(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                     const UnscentedOptions& options, SigmaPoints* out, std::string* why) {
  const std::string bad = options.validate();
  if (!bad.empty()) {
    setWhy(why, "invalid unscented options: " + bad);
    return false;
  }
  const long L = mean.size();
  if (L == 0 || cov.rows() != L || cov.cols() != L) {
    setWhy(why, "mean and covariance sizes do not match");
    return false;
  }
  if (!mean.allFinite()) {
    setWhy(why, "non-finite mean");
    return false;
  }
  const double c = options.alpha * options.alpha * (static_cast<double>(L) + options.kappa);
  if (!(c > 0.0)) {
    setWhy(why, "alpha^2 (L + kappa) must be > 0");
    return false;
  }
  Eigen::MatrixXd S;
  if (!covarianceSqrt(cov, options.psd_tolerance, &S, &out->semidefinite)) {
    setWhy(why, "covariance is not finite, symmetric and positive semi-definite");
    return false;
  }
  const double lambda = c - static_cast<double>(L);
  const double spread = std::sqrt(c);
  out->points.resize(L, 2 * L + 1);
  out->points.col(0) = mean;
  for (long i = 0; i < L; ++i) {
    out->points.col(1 + i) = mean + spread * S.col(i);
    out->points.col(1 + L + i) = mean - spread * S.col(i);
  }
  out->wm = Eigen::VectorXd::Constant(2 * L + 1, 0.5 / c);
  out->wc = out->wm;
  out->wm(0) = lambda / c;
  out->wc(0) = lambda / c + 1.0 - options.alpha * options.alpha + options.beta;
  return true;
}

UtResult unscentedPropagate(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                            const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                            const UnscentedOptions& options) {
  UtResult r;
  SigmaPoints sp;
  if (!f) {
    r.why = "no function";
    return r;
  }
  if (!makeSigmaPoints(mean, cov, options, &sp, &r.why)) return r;
  r.semidefinite = sp.semidefinite;
  const long n = sp.points.cols();
  std::vector<Eigen::VectorXd> y(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    y[static_cast<std::size_t>(i)] = f(sp.points.col(i));
    const Eigen::VectorXd& yi = y[static_cast<std::size_t>(i)];
    if (yi.size() == 0 || yi.size() != y[0].size() || !yi.allFinite()) {
      r.why = "the function returned an empty, inconsistent or non-finite value";
      return r;
    }
  }
  const long M = y[0].size();
  r.mean = Eigen::VectorXd::Zero(M);
  for (long i = 0; i < n; ++i) r.mean += sp.wm(i) * y[static_cast<std::size_t>(i)];
  r.cov = Eigen::MatrixXd::Zero(M, M);
  r.cross = Eigen::MatrixXd::Zero(mean.size(), M);
  for (long i = 0; i < n; ++i) {
    const Eigen::VectorXd dy = y[static_cast<std::size_t>(i)] - r.mean;
    r.cov.noalias() += sp.wc(i) * dy * dy.transpose();
    r.cross.noalias() += sp.wc(i) * (sp.points.col(i) - mean) * dy.transpose();
  }
  r.cov = 0.5 * (r.cov + r.cov.transpose());
  r.ok = true;
  return r;
}

NavState navStateRetract(const NavState& x, const Vec15& dx) {
  NavState y = x;
  y.pose.translation() += dx.segment<3>(kErrP);
  y.pose.linear() = Eigen::Quaterniond(x.pose.linear() * expSO3(dx.segment<3>(kErrR)))
                        .normalized()
                        .toRotationMatrix();
  y.velocity += dx.segment<3>(kErrV);
  y.gyro_bias += dx.segment<3>(kErrBg);
  y.accel_bias += dx.segment<3>(kErrBa);
  return y;
}

Vec15 navStateLocal(const NavState& base, const NavState& x) {
  Vec15 d;
  d.segment<3>(kErrP) = x.pose.translation() - base.pose.translation();
  d.segment<3>(kErrR) = logSO3(base.pose.linear().transpose() * x.pose.linear());
  d.segment<3>(kErrV) = x.velocity - base.velocity;
  d.segment<3>(kErrBg) = x.gyro_bias - base.gyro_bias;
  d.segment<3>(kErrBa) = x.accel_bias - base.accel_bias;
  return d;
}

NavUtResult unscentedPropagateNavState(const NavState& x, const Mat15& P,
                                       const std::vector<ImuSample>& samples,
                                       const PreintegrationOptions& noise,
                                       const UnscentedOptions& options) {
  NavUtResult r;
  if (samples.size() < 2) {
    r.why = "fewer than two IMU samples";
    return r;
  }
  if (!x.pose.matrix().allFinite() || !x.velocity.allFinite() || !x.gyro_bias.allFinite() ||
      !x.accel_bias.allFinite() || !std::isfinite(x.t)) {
    r.why = "non-finite state";
    return r;
  }
  if (std::abs(x.t - samples.front().t) > 1e-6) {
    r.why = "the state is not at the first sample's stamp";
    return r;
  }
  // The process noise of the interval, from the preintegration at the state's biases.
  ImuPreintegration pre(noise, x.gyro_bias, x.accel_bias);
  for (std::size_t k = 1; k < samples.size(); ++k) {
    if (!pre.integrateSamples(samples[k - 1], samples[k], &r.why)) return r;
  }
  SigmaPoints sp;
  if (!makeSigmaPoints(Vec15::Zero(), P, options, &sp, &r.why)) return r;
  const long n = sp.points.cols();
  std::vector<NavState> y(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    NavState s = navStateRetract(x, sp.points.col(i));
    for (std::size_t k = 1; k < samples.size(); ++k) {
      if (!strapdownStep(s, samples[k - 1], samples[k])) {
        r.why = "strapdown refused a sample interval";
        return r;
      }
    }
    y[static_cast<std::size_t>(i)] = s;
  }
  // Weighted tangent mean around the central point, then re-centred once.
  Vec15 mean_d = Vec15::Zero();
  for (long i = 0; i < n; ++i) mean_d += sp.wm(i) * navStateLocal(y[0], y[static_cast<std::size_t>(i)]);
  r.mean = navStateRetract(y[0], mean_d);
  Mat15 C = Mat15::Zero();
  for (long i = 0; i < n; ++i) {
    const Vec15 d = navStateLocal(r.mean, y[static_cast<std::size_t>(i)]);
    C.noalias() += sp.wc(i) * d * d.transpose();
  }
  r.cov_no_noise = 0.5 * (C + C.transpose());
  r.cov = r.cov_no_noise + pre.processNoise(x);
  if (!r.cov.allFinite()) {
    r.why = "non-finite propagated covariance";
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
