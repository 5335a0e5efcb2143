#include "dynamic_fusion_slam/core/fusion/motion_prediction.h"

#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"
#include "dynamic_fusion_slam/core/imu/unscented_transform.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

Mat6 predictRelativeMotionCovariance(const SlidingWindowGraph& graph, const SlidingWindowOptions& options,
                                     double imu_cov_scale, const Mat15& fallback, double ta, double tb,
                                     const NavState& state_b) {
  const GraphNode* a = graph.find(ta);
  Mat15 P = a && a->has_cov ? a->cov : fallback;
  P.topRows<6>().setZero();  // node a's pose is held: the measurement is relative to it
  P.leftCols<6>().setZero();
  const NavState sa = a ? unpackNode(a->x.data(), a->t) : state_b;
  Mat15 Pb = Mat15::Zero();
  bool done = false;
  const double dt = tb - ta;
  if (options.use_imu && a && graph.imuUntil() >= tb && dt > 0.0) {
    const std::vector<ImuSample> samples = graph.imuSlice(ta, tb);
    PreintegrationOptions noise = options.imu;
    noise.gyro_noise_density *= std::sqrt(imu_cov_scale);
    noise.accel_noise_density *= std::sqrt(imu_cov_scale);
    if (samples.size() >= 2 && options.adaptive.enable_unscented) {
      UnscentedOptions u;
      u.alpha = options.adaptive.ut_alpha;
      u.beta = options.adaptive.ut_beta;
      u.kappa = options.adaptive.ut_kappa;
      const NavUtResult r = unscentedPropagateNavState(sa, P, samples, noise, u);
      if (r.ok) {
        Pb = r.cov;
        done = true;
      }
    }
    if (!done && samples.size() >= 2) {
      ImuPreintegration pre(noise, sa.gyro_bias, sa.accel_bias);
      if (pre.integrateInterval(samples, ta, tb)) {
        Pb = pre.propagateCovariance(sa, P);
        done = true;
      }
    }
  }
  if (!done) {  // constant-velocity motion model
    const double d = std::max(dt, 1e-3);
    const double sa2 = options.motion.accel * options.motion.accel;
    const double sr = options.motion.rotation * d;
    Pb.block<3, 3>(kErrP, kErrP) =
        Mat3::Identity() * (sa2 * d * d * d / 3.0) + P.block<3, 3>(kErrV, kErrV) * d * d;
    Pb.block<3, 3>(kErrR, kErrR) = Mat3::Identity() * (sr * sr);
  }
  Mat6 J = Mat6::Identity();  // world position -> body frame at b
  J.topLeftCorner<3, 3>() = state_b.pose.linear().transpose();
  const Mat6 S = J * Pb.topLeftCorner<6, 6>() * J.transpose();
  return 0.5 * (S + S.transpose());
}

}  // namespace core
}  // namespace dynamic_fusion_slam
