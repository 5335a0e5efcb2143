// SlidingWindowOptions: its checks (EstimatorOptions::validate, i.e. the fusion nodelet's parameters
// and the tools) and the options it derives for its parts.
#include "dynamic_fusion_slam/core/fusion/sliding_window_estimator.h"

#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {

std::string SlidingWindowOptions::validate() const {
  std::ostringstream why;
  why << adaptive.validate() << imu.validate();
  if (!(node_merge_tolerance > 0.0 && node_merge_tolerance < 0.05)) {
    why << "node_merge_tolerance must be in (0, 0.05) s; ";
  }
  if (!(odometry_node_interval > 0.0) || !(imu_node_interval > 0.0)) {
    why << "node intervals must be > 0; ";
  }
  if (!(max_imu_wait >= 0.0)) why << "max_imu_wait must be >= 0; ";
  if (!(odometry_covariance_scale > 0.0) || !std::isfinite(odometry_covariance_scale)) {
    why << "odometry_covariance_scale must be finite and > 0; ";
  }
  if (!(max_future > 0.0)) why << "max_future must be > 0; ";
  if (!(anchor_history > 0.0)) why << "anchor_history must be > 0; ";
  if (init_samples < 10) why << "init_samples must be >= 10; ";
  const double sig[] = {init_sigma_position, init_sigma_yaw,      init_sigma_tilt,
                        init_sigma_velocity, init_sigma_gyro_bias, init_sigma_accel_bias};
  for (double s : sig) {
    if (!(s > 0.0) || !std::isfinite(s)) {
      why << "initial sigmas must be > 0; ";
      break;
    }
  }
  if (!(conservative_bias_hold >= 1.0)) why << "conservative_bias_hold must be >= 1; ";
  why << chain.validate();
  if (!(degenerate_sigma >= 0.0) || !std::isfinite(degenerate_sigma)) why << "degenerate_sigma must be >= 0; ";
  if (covariance_every < 1) why << "covariance_every must be >= 1; ";
  return why.str();
}

ChainOptions SlidingWindowOptions::effectiveChain() const {
  ChainOptions c = chain;
  c.stamp_tolerance = node_merge_tolerance;
  return c;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
