/**
 * @file unscented_transform.h
 * @brief The unscented transform (the paper's Eq. 5): a Gaussian (mean, covariance) pushed
 * through a nonlinear function with 2L+1 sigma points, and its manifold version for the
 * navigation state propagated through the IMU dynamics over a preintegration interval.
 *
 * Scaled sigma points (Julier 2002; Wan & van der Merwe 2000): lambda = alpha^2 (L + kappa) - L,
 *   X_0 = mu,  X_{+-i} = mu +- sqrt(L + lambda) S_i,  S S^T = P (Cholesky, or an eigen
 *   decomposition with clamped eigenvalues when P is only semi-definite),
 *   Wm_0 = lambda / (L + lambda), Wc_0 = Wm_0 + 1 - alpha^2 + beta, W_i = 1 / (2 (L + lambda)).
 * The defaults (alpha 1, beta 2, kappa 0) give non-negative weights, so the output covariance
 * is positive semi-definite by construction.
 *
 * Navigation state: the 15-dim error state of imu_preintegration.h (position, rotation as a
 * right perturbation, velocity, gyro bias, accel bias, world frame, kErr* offsets).
 */
#pragma once

#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"
#include "dynamic_fusion_slam/core/types.h"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

struct UnscentedOptions {
  double alpha = 1.0;   ///< spread of the sigma points, (0, 1]
  double beta = 2.0;    ///< prior knowledge of the distribution (2: Gaussian), >= 0
  double kappa = 0.0;   ///< secondary scaling, L + kappa > 0
  /// Negative eigenvalues down to -psd_tolerance * max eigenvalue are clamped to zero; more
  /// negative ones refuse the covariance.
  double psd_tolerance = 1e-9;
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Sigma points and weights for a given dimension.
struct SigmaPoints {
  Eigen::MatrixXd points;  ///< L x (2L+1), column 0 the mean
  Eigen::VectorXd wm;      ///< mean weights
  Eigen::VectorXd wc;      ///< covariance weights
  bool semidefinite = false;  ///< the eigen fallback was used
};

/// Result of a vector unscented transform.
struct UtResult {
  bool ok = false;
  std::string why;          ///< reason when !ok
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
  Eigen::MatrixXd cross;    ///< cross-covariance input x output (L x M), for Kalman gains
  bool semidefinite = false;
};

/**
 * Square root S (S S^T = P) of a symmetric covariance: Cholesky, else eigen decomposition with
 * the tolerated negative eigenvalues clamped. False when P is not finite, not square, or
 * clearly indefinite.
 */
bool covarianceSqrt(const Eigen::MatrixXd& P, double psd_tolerance, Eigen::MatrixXd* S,
                    bool* semidefinite = nullptr);

/// Sigma points of (mean, cov); false (reason in @p why) on a bad covariance or options.
bool makeSigmaPoints(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                     const UnscentedOptions& options, SigmaPoints* out, std::string* why = nullptr);

/// Propagates (mean, cov) through @p f. @p f must return vectors of one size, finite.
UtResult unscentedPropagate(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                            const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                            const UnscentedOptions& options = UnscentedOptions());

/// Boxplus of the navigation state: position, velocity, biases additive, R Exp(dphi).
NavState navStateRetract(const NavState& x, const Vec15& dx);
/// Boxminus: the error state taking @p base to @p x (inverse of navStateRetract).
Vec15 navStateLocal(const NavState& base, const NavState& x);

/// Result of the navigation-state unscented propagation.
struct NavUtResult {
  bool ok = false;
  std::string why;
  NavState mean;
  Mat15 cov = Mat15::Zero();   ///< including the IMU process noise of the interval
  Mat15 cov_no_noise = Mat15::Zero();  ///< the state uncertainty transported only
};

/**
 * Propagates the navigation state @p x (at samples' first stamp) and its 15x15 covariance
 * @p P through the strapdown dynamics over consecutive @p samples (IMU frame = body, at least
 * two, increasing stamps). Each sigma point is integrated with its own biases by
 * strapdownStep; the mean is the weighted tangent mean around the propagated central point
 * (one re-centring iteration). The IMU noise and bias random walk over the interval (from the
 * preintegration covariance with @p noise) are added to the result. All or nothing.
 */
NavUtResult unscentedPropagateNavState(const NavState& x, const Mat15& P,
                                       const std::vector<ImuSample>& samples,
                                       const PreintegrationOptions& noise = PreintegrationOptions(),
                                       const UnscentedOptions& options = UnscentedOptions());

}  // namespace core
}  // namespace dynamic_fusion_slam
