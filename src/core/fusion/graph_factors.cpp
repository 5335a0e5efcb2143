#include "dynamic_fusion_slam/core/fusion/graph_factors.h"

#include "dynamic_fusion_slam/core/fusion/graph_node.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <memory>

namespace dynamic_fusion_slam {
namespace core {
namespace {

template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;

template <typename T>
Eigen::Quaternion<T> expQ(const V3<T>& w) {
  const T aa[3] = {w[0], w[1], w[2]};
  T q[4];  // w x y z
  ceres::AngleAxisToQuaternion(aa, q);
  return Eigen::Quaternion<T>(q[0], q[1], q[2], q[3]);
}

template <typename T>
V3<T> logQ(const Eigen::Quaternion<T>& q) {
  const T qq[4] = {q.w(), q.x(), q.y(), q.z()};
  T aa[3];
  ceres::QuaternionToAngleAxis(qq, aa);
  return V3<T>(aa[0], aa[1], aa[2]);
}

/// A x for a constant matrix A and a vector x of Jets, without A.cast<T>(): each product is
/// a double times a Jet (one multiply per derivative) instead of a Jet times a Jet, and zero
/// entries are skipped (a square-root information from a Cholesky factor is triangular, and
/// the biases' rows are mostly zero). Autodiff of the IMU factor spent most of its time in
/// the cast product with the 15 x 15 whitening.
template <typename T, int R, int C>
Eigen::Matrix<T, R, 1> timesConstant(const Eigen::Matrix<double, R, C>& A,
                                     const Eigen::Matrix<T, C, 1>& x) {
  Eigen::Matrix<T, R, 1> y;
  for (int i = 0; i < R; ++i) {
    y[i] = T(0.0);
    for (int j = 0; j < C; ++j) {
      if (A(i, j) != 0.0) y[i] += A(i, j) * x[j];
    }
  }
  return y;
}

/// E = Z^-1 T_a^-1 T_b as (translation, rotation vector), unwhitened.
template <typename T>
void poseError(const Eigen::Quaterniond& qz, const Vec3& tz, const V3<T>& pa,
               const Eigen::Quaternion<T>& qa, const V3<T>& pb, const Eigen::Quaternion<T>& qb,
               T* e) {
  const Eigen::Quaternion<T> qzT = qz.conjugate().cast<T>();
  const Eigen::Quaternion<T> qab = qa.conjugate() * qb;
  const V3<T> tab = qa.conjugate() * (pb - pa);
  const V3<T> te = qzT * (tab - tz.cast<T>());
  const V3<T> re = logQ<T>(qzT * qab);
  for (int i = 0; i < 3; ++i) {
    e[i] = te[i];
    e[3 + i] = re[i];
  }
}

struct ImuFunctor {
  double dt;
  Eigen::Quaterniond dq;
  Vec3 dv, dp, bg0, ba0, g;
  Mat3 dRdBg, dVdBg, dVdBa, dPdBg, dPdBa;
  Mat15 sqrt_info;

  template <typename T>
  bool operator()(const T* xi, const T* xj, T* out) const {
    const Eigen::Map<const V3<T>> pi(xi + kNodeP), vi(xi + kNodeV), bgi(xi + kNodeBg),
        bai(xi + kNodeBa);
    const Eigen::Map<const Eigen::Quaternion<T>> qi(xi + kNodeQ);
    const Eigen::Map<const V3<T>> pj(xj + kNodeP), vj(xj + kNodeV), bgj(xj + kNodeBg),
        baj(xj + kNodeBa);
    const Eigen::Map<const Eigen::Quaternion<T>> qj(xj + kNodeQ);
    const V3<T> dbg = bgi - bg0.cast<T>();
    const V3<T> dba = bai - ba0.cast<T>();
    const Eigen::Quaternion<T> dq_c = dq.cast<T>() * expQ<T>(timesConstant<T>(dRdBg, dbg));
    const V3<T> dv_c = dv.cast<T>() + timesConstant<T>(dVdBg, dbg) + timesConstant<T>(dVdBa, dba);
    const V3<T> dp_c = dp.cast<T>() + timesConstant<T>(dPdBg, dbg) + timesConstant<T>(dPdBa, dba);
    const Eigen::Quaternion<T> qiT = qi.conjugate();
    const T tdt(dt);
    Eigen::Matrix<T, 15, 1> r;
    r.template segment<3>(kErrP) =
        qiT * (pj - pi - vi * tdt - T(0.5) * g.cast<T>() * tdt * tdt) - dp_c;
    r.template segment<3>(kErrR) = logQ<T>(dq_c.conjugate() * qiT * qj);
    r.template segment<3>(kErrV) = qiT * (vj - vi - g.cast<T>() * tdt) - dv_c;
    r.template segment<3>(kErrBg) = bgj - bgi;
    r.template segment<3>(kErrBa) = baj - bai;
    Eigen::Map<Eigen::Matrix<T, 15, 1>> res(out);
    res = timesConstant<T>(sqrt_info, r);
    return true;
  }
};

struct RelativeFunctor {
  Eigen::Quaterniond qz;
  Vec3 tz;
  Mat6 sqrt_info;

  template <typename T>
  bool operator()(const T* xa, const T* xb, T* out) const {
    T e[6];
    poseError<T>(qz, tz, Eigen::Map<const V3<T>>(xa + kNodeP),
                 Eigen::Map<const Eigen::Quaternion<T>>(xa + kNodeQ),
                 Eigen::Map<const V3<T>>(xb + kNodeP),
                 Eigen::Map<const Eigen::Quaternion<T>>(xb + kNodeQ), e);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> res(out);
    const Eigen::Matrix<T, 6, 1> raw = Eigen::Map<const Eigen::Matrix<T, 6, 1>>(e);
    res = timesConstant<T>(sqrt_info, raw);
    return true;
  }
};

struct AnchoredFunctor {
  Eigen::Quaterniond qz, qa;
  Vec3 tz, pa;
  Mat6 sqrt_info;

  template <typename T>
  bool operator()(const T* xb, T* out) const {
    T e[6];
    poseError<T>(qz, tz, V3<T>(pa.cast<T>()), Eigen::Quaternion<T>(qa.cast<T>()),
                 Eigen::Map<const V3<T>>(xb + kNodeP),
                 Eigen::Map<const Eigen::Quaternion<T>>(xb + kNodeQ), e);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> res(out);
    const Eigen::Matrix<T, 6, 1> raw = Eigen::Map<const Eigen::Matrix<T, 6, 1>>(e);
    res = timesConstant<T>(sqrt_info, raw);
    return true;
  }
};

/// Pose factors read only the pose head of each node block (kNodeP, kNodeQ: the first
/// kPoseHead doubles). Differentiating them over the whole block gave every residual Jets of
/// 16 (one block) or 32 (two blocks) derivatives, 9 of them per block always zero. This cost
/// function keeps the blocks' size of 16 for the graph and the marginalisation, runs the pose
/// functor's autodiff over the heads only (7 or 14 derivatives) on the same block pointers,
/// and writes the heads' Jacobians into the full ones, the columns of velocity and biases zero.
constexpr int kPoseHead = kNodeQ + 4;
static_assert(kNodeP == 0 && kNodeQ == 3 && kNodeV == kPoseHead, "the pose heads the node block");

template <int kResiduals, int kBlocks>
class PoseHeadCost : public ceres::CostFunction {
 public:
  /// Takes @p head_cost: an autodiff cost over @p kBlocks parameter blocks of kPoseHead.
  explicit PoseHeadCost(ceres::CostFunction* head_cost) : head_(head_cost) {
    set_num_residuals(kResiduals);
    for (int k = 0; k < kBlocks; ++k) mutable_parameter_block_sizes()->push_back(kNodeSize);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!jacobians) return head_->Evaluate(parameters, residuals, nullptr);
    double head_jacobians[kBlocks][kResiduals * kPoseHead];
    double* head_ptrs[kBlocks];
    for (int k = 0; k < kBlocks; ++k) head_ptrs[k] = jacobians[k] ? head_jacobians[k] : nullptr;
    if (!head_->Evaluate(parameters, residuals, head_ptrs)) return false;
    for (int k = 0; k < kBlocks; ++k) {
      if (!jacobians[k]) continue;
      for (int r = 0; r < kResiduals; ++r) {
        double* row = jacobians[k] + r * kNodeSize;
        for (int c = 0; c < kPoseHead; ++c) row[c] = head_jacobians[k][r * kPoseHead + c];
        for (int c = kPoseHead; c < kNodeSize; ++c) row[c] = 0.0;
      }
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> head_;
};

struct MotionFunctor {
  double dt;
  double inv_sp, inv_sr, inv_sv, inv_sbg, inv_sba;

  template <typename T>
  bool operator()(const T* xi, const T* xj, T* out) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qi(xi + kNodeQ), qj(xj + kNodeQ);
    const T tdt(dt);
    for (int k = 0; k < 3; ++k) {
      out[kErrP + k] = (xj[kNodeP + k] - xi[kNodeP + k] - xi[kNodeV + k] * tdt) * T(inv_sp);
      out[kErrV + k] = (xj[kNodeV + k] - xi[kNodeV + k]) * T(inv_sv);
      out[kErrBg + k] = (xj[kNodeBg + k] - xi[kNodeBg + k]) * T(inv_sbg);
      out[kErrBa + k] = (xj[kNodeBa + k] - xi[kNodeBa + k]) * T(inv_sba);
    }
    const V3<T> dr = logQ<T>(qi.conjugate() * qj);
    for (int k = 0; k < 3; ++k) out[kErrR + k] = dr[k] * T(inv_sr);
    return true;
  }
};

struct DecayFunctor {
  Mat3 U;
  double retain;
  double inv_sigma;

  template <typename T>
  bool operator()(const T* xi, const T* xj, T* out) const {
    const Eigen::Map<const V3<T>> vi(xi + kNodeV), vj(xj + kNodeV);
    const Mat3 A = Mat3::Identity() - (1.0 - retain) * U;
    const V3<T> r = U.cast<T>() * (vj - A.cast<T>() * vi) * T(inv_sigma);
    for (int k = 0; k < 3; ++k) out[k] = r[k];
    return true;
  }
};

struct PoseOnlyHoldFunctor {
  template <typename T>
  bool operator()(const T* x, T* out) const {
    for (int k = 0; k < 9; ++k) out[k] = x[kNodeV + k];
    return true;
  }
};

}  // namespace

Eigen::MatrixXd sqrtInformation(const Eigen::MatrixXd& cov) {
  if (cov.rows() != cov.cols() || cov.rows() == 0 || !cov.allFinite()) return {};
  const Eigen::MatrixXd sym = 0.5 * (cov + cov.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt(sym);
  if (llt.info() == Eigen::Success) {
    // cov = L L^T  ->  cov^-1 = L^-T L^-1, so S = L^-1 (lower) gives S^T S = cov^-1.
    const Eigen::MatrixXd L = llt.matrixL();
    return L.triangularView<Eigen::Lower>().solve(
        Eigen::MatrixXd::Identity(cov.rows(), cov.cols()));
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sym);
  if (es.info() != Eigen::Success) return {};
  const double top = es.eigenvalues().maxCoeff();
  if (!(top > 0.0)) return {};
  const Eigen::VectorXd ev = es.eigenvalues().cwiseMax(1e-12 * top);
  return ev.cwiseSqrt().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
}

Vec6 relativePoseError(const Pose3& Z, const Pose3& T_a, const Pose3& T_b) {
  const Pose3 E = Z.inverse() * T_a.inverse() * T_b;
  Vec6 e;
  e.head<3>() = E.translation();
  e.tail<3>() = logSO3(E.linear());
  return e;
}

ceres::CostFunction* makeImuFactor(const ImuPreintegration& pre, double covariance_scale,
                                   double bias_info_scale) {
  if (!(covariance_scale > 0.0) || !std::isfinite(covariance_scale)) return nullptr;
  const Eigen::MatrixXd S = sqrtInformation(pre.covariance15() * covariance_scale);
  if (S.size() == 0 || !(pre.deltaTime() > 0.0)) return nullptr;
  auto* f = new ImuFunctor;
  f->dt = pre.deltaTime();
  f->dq = Eigen::Quaterniond(pre.deltaR()).normalized();
  f->dv = pre.deltaV();
  f->dp = pre.deltaP();
  f->bg0 = pre.gyroBias();
  f->ba0 = pre.accelBias();
  f->g = pre.options().gravity;
  f->dRdBg = pre.dRdBg();
  f->dVdBg = pre.dVdBg();
  f->dVdBa = pre.dVdBa();
  f->dPdBg = pre.dPdBg();
  f->dPdBa = pre.dPdBa();
  f->sqrt_info = S;
  if (bias_info_scale > 0.0 && bias_info_scale != 1.0) {
    f->sqrt_info.bottomRows<6>() *= std::sqrt(bias_info_scale);
  }
  return new ceres::AutoDiffCostFunction<ImuFunctor, 15, kNodeSize, kNodeSize>(f);
}

ceres::CostFunction* makeRelativePoseFactor(const Pose3& Z, const Mat6& covariance) {
  const Eigen::MatrixXd S = sqrtInformation(covariance);
  if (S.size() == 0) return nullptr;
  auto* f = new RelativeFunctor;
  f->qz = Eigen::Quaterniond(Z.linear()).normalized();
  f->tz = Z.translation();
  f->sqrt_info = S;
  return new PoseHeadCost<6, 2>(
      new ceres::AutoDiffCostFunction<RelativeFunctor, 6, kPoseHead, kPoseHead>(f));
}

ceres::CostFunction* makeAnchoredPoseFactor(const Pose3& T_anchor, const Pose3& Z,
                                            const Mat6& covariance) {
  const Eigen::MatrixXd S = sqrtInformation(covariance);
  if (S.size() == 0) return nullptr;
  auto* f = new AnchoredFunctor;
  f->qz = Eigen::Quaterniond(Z.linear()).normalized();
  f->tz = Z.translation();
  f->qa = Eigen::Quaterniond(T_anchor.linear()).normalized();
  f->pa = T_anchor.translation();
  f->sqrt_info = S;
  return new PoseHeadCost<6, 1>(new ceres::AutoDiffCostFunction<AnchoredFunctor, 6, kPoseHead>(f));
}

ceres::CostFunction* makeMotionModelFactor(double dt, const MotionModelSigmas& s) {
  if (!(dt > 0.0) || !(s.accel > 0.0) || !(s.rotation > 0.0) || !(s.gyro_bias > 0.0) ||
      !(s.accel_bias > 0.0)) {
    return nullptr;
  }
  auto* f = new MotionFunctor;
  f->dt = dt;
  // White acceleration a: v grows by a sqrt(dt), p by a dt^1.5 / sqrt(3).
  f->inv_sv = 1.0 / (s.accel * std::sqrt(dt));
  f->inv_sp = 1.0 / (s.accel * std::pow(dt, 1.5) / std::sqrt(3.0));
  f->inv_sr = 1.0 / (s.rotation * dt);
  f->inv_sbg = 1.0 / (s.gyro_bias * std::sqrt(dt));
  f->inv_sba = 1.0 / (s.accel_bias * std::sqrt(dt));
  return new ceres::AutoDiffCostFunction<MotionFunctor, 15, kNodeSize, kNodeSize>(f);
}

ceres::CostFunction* makeVelocityDecayFactor(const Mat3& unobserved_world, double retain,
                                             double sigma) {
  if (!(sigma > 0.0) || !unobserved_world.allFinite() || !std::isfinite(retain)) return nullptr;
  auto* f = new DecayFunctor;
  f->U = unobserved_world;
  f->retain = retain;
  f->inv_sigma = 1.0 / sigma;
  return new ceres::AutoDiffCostFunction<DecayFunctor, 3, kNodeSize, kNodeSize>(f);
}

ceres::CostFunction* makePoseOnlyHoldFactor() {
  return new ceres::AutoDiffCostFunction<PoseOnlyHoldFunctor, 9, kNodeSize>(new PoseOnlyHoldFunctor);
}

}  // namespace core
}  // namespace dynamic_fusion_slam
