#include "dynamic_fusion_slam/core/lidar/registration.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/lidar/preprocessing.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// R(q) p for the stored quaternion q = (x, y, z, w) (Eigen's order) and its 3x4 Jacobian
/// with respect to (x, y, z, w): R(q) p = p + 2 w (v x p) + 2 v x (v x p), v = (x, y, z),
/// the polynomial Eigen evaluates (so the derivative is exact for the ambient parameters that
/// Ceres' EigenQuaternionManifold then projects onto its tangent space).
inline void rotateWithJacobian(const double* q, const Vec3& p, Vec3* Rp, Eigen::Matrix<double, 3, 4>* J) {
  const Vec3 v(q[0], q[1], q[2]);
  const double w = q[3];
  const Vec3 vxp = v.cross(p);
  *Rp = p + 2.0 * w * vxp + 2.0 * v.cross(vxp);
  if (J == nullptr) return;
  const double vp = v.dot(p);
  J->leftCols<3>() = -2.0 * w * skew(p) + 2.0 * (vp * Mat3::Identity() + v * p.transpose() - 2.0 * p * v.transpose());
  J->col(3) = 2.0 * vxp;
}

/// Signed point-to-plane distance n.(R p + t) + d, analytic Jacobians (4 quaternion, 3 t).
class PlaneResidual : public ceres::SizedCostFunction<1, 4, 3> {
 public:
  PlaneResidual(const Vec3& p, const Vec3& n, double d) : p_(p), n_(n), d_(d) {}
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    Vec3 Rp;
    Eigen::Matrix<double, 3, 4> dq;
    const bool want_q = J != nullptr && J[0] != nullptr;
    rotateWithJacobian(x[0], p_, &Rp, want_q ? &dq : nullptr);
    r[0] = n_.dot(Rp + Vec3(x[1][0], x[1][1], x[1][2])) + d_;
    if (J == nullptr) return true;
    if (want_q) {
      Eigen::Map<Eigen::Matrix<double, 1, 4>> Jq(J[0]);
      Jq = n_.transpose() * dq;
    }
    if (J[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 1, 3>> Jt(J[1]);
      Jt = n_.transpose();
    }
    return true;
  }

 private:
  Vec3 p_, n_;
  double d_;
};

/// Point-to-line distance as the 3-vector (R p + t - a) x u, analytic Jacobians.
class LineResidual : public ceres::SizedCostFunction<3, 4, 3> {
 public:
  LineResidual(const Vec3& p, const Vec3& a, const Vec3& u) : p_(p), a_(a), u_(u), neg_ux_(-skew(u)) {}
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    Vec3 Rp;
    Eigen::Matrix<double, 3, 4> dq;
    const bool want_q = J != nullptr && J[0] != nullptr;
    rotateWithJacobian(x[0], p_, &Rp, want_q ? &dq : nullptr);
    const Vec3 w = Rp + Vec3(x[1][0], x[1][1], x[1][2]) - a_;
    Eigen::Map<Vec3> res(r);
    res = w.cross(u_);  // = -[u]x w
    if (J == nullptr) return true;
    using RowMajor34 = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;
    using RowMajor33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    if (want_q) {
      Eigen::Map<RowMajor34> Jq(J[0]);
      Jq = neg_ux_ * dq;
    }
    if (J[1] != nullptr) {
      Eigen::Map<RowMajor33> Jt(J[1]);
      Jt = neg_ux_;
    }
    return true;
  }

 private:
  Vec3 p_, a_, u_;
  Mat3 neg_ux_;
};

struct Correspondence {
  bool plane = true;
  Vec3 p = Vec3::Zero();       // source point
  Vec3 n_or_u = Vec3::UnitZ(); // plane normal or line direction
  Vec3 a = Vec3::Zero();       // point on the line
  double d = 0.0;
};

Vec3 residualOf(const Correspondence& c, const Pose3& T) {
  const Vec3 q = T * c.p;
  if (c.plane) return Vec3(c.n_or_u.dot(q) + c.d, 0, 0);
  return (q - c.a).cross(c.n_or_u);
}

void findCorrespondences(const FeatureSet& src, const FeatureMap& map, const Pose3& T,
                         const RegistrationOptions& opt, double max_dist, double max_res,
                         std::vector<Correspondence>* out, int* n_edge, int* n_plane) {
  out->clear();
  *n_edge = *n_plane = 0;
  std::vector<int> idx;
  std::vector<float> d2;
  const float max_d2 = static_cast<float>(max_dist * max_dist);
  const Eigen::Affine3f Tf(T.matrix().cast<float>());
  auto query = [&](const PointT& p) {
    PointT q;
    q.getVector3fMap() = Tf * p.getVector3fMap();
    return q;
  };
  if (opt.use_edges) {
    for (const auto& p : *src.edges) {
      const PointT q = query(p);
      if (map.nearestEdges(q, opt.knn_edge, &idx, &d2) < opt.knn_edge || d2.back() > max_d2) continue;
      const LineFit f = fitLine(map.edges(), idx, opt.fit);
      if (!f.ok) continue;
      Correspondence c;
      c.plane = false;
      c.p = p.getVector3fMap().cast<double>();
      c.n_or_u = f.direction;
      c.a = f.point;
      if (residualOf(c, T).norm() > max_res) continue;
      out->push_back(c);
      ++*n_edge;
    }
  }
  for (const auto& p : *src.planes) {
    const PointT q = query(p);
    if (map.nearestPlanes(q, opt.knn, &idx, &d2) < opt.knn || d2.back() > max_d2) continue;
    const PlaneFit f = fitPlane(map.planes(), idx, opt.fit);
    if (!f.ok) continue;
    Correspondence c;
    c.plane = true;
    c.p = p.getVector3fMap().cast<double>();
    c.n_or_u = f.normal;
    c.d = f.d;
    if (std::abs(residualOf(c, T)(0)) > max_res) continue;
    out->push_back(c);
    ++*n_plane;
  }
}

/// Gauss-Newton Hessian J^T W J w.r.t. the right perturbation (d_trans, d_rot) at T.
Mat6 hessianAt(const std::vector<Correspondence>& cs, const Pose3& T, const ceres::LossFunction& loss,
               double* weighted_sq, double* dof, double* sq_sum) {
  Mat6 H = Mat6::Zero();
  *weighted_sq = *dof = *sq_sum = 0.0;
  const Mat3 R = T.linear();
  for (const auto& c : cs) {
    const Vec3 r = residualOf(c, T);
    const double s = r.squaredNorm();
    double rho[3];
    loss.Evaluate(s, rho);
    const double w = rho[1];
    Eigen::Matrix<double, 3, 6> dq;  // d(R p + t) / d(dt, dtheta)
    dq.leftCols<3>() = R;
    dq.rightCols<3>() = -R * skew(c.p);
    if (c.plane) {
      const Eigen::Matrix<double, 1, 6> J = c.n_or_u.transpose() * dq;
      H += w * J.transpose() * J;
      *dof += 1.0;
    } else {
      const Eigen::Matrix<double, 3, 6> J = -skew(c.n_or_u) * dq;
      H += w * J.transpose() * J;
      *dof += 2.0;
    }
    *weighted_sq += w * s;
    *sq_sum += s;
  }
  return H;
}

}  // namespace

std::string RegistrationOptions::validate() const {
  std::ostringstream s;
  if (max_iterations < 1 || solver_iterations < 1) s << "iteration counts must be >= 1; ";
  if (knn < 3 || knn > 20 || knn_edge < 2 || knn_edge > 20) s << "knn must be in [3, 20], knn_edge in [2, 20]; ";
  if (!(max_correspondence_distance > 0.0) || !(initial_correspondence_distance > 0.0)) {
    s << "correspondence distances must be > 0; ";
  }
  if (!(max_point_to_plane > 0.0) || !(initial_point_to_plane > 0.0)) s << "point-to-feature gates must be > 0; ";
  if (!(loss_scale > 0.0)) s << "loss_scale must be > 0; ";
  if (!(inlier_distance > 0.0)) s << "inlier_distance must be > 0; ";
  if (min_correspondences < 6) s << "min_correspondences must be >= 6; ";
  if (!(fit.plane_eigen_ratio > 0.0 && fit.plane_eigen_ratio < 1.0)) s << "plane_eigen_ratio in (0,1); ";
  if (!(fit.line_eigen_ratio > 1.0)) s << "line_eigen_ratio must be > 1; ";
  s << degeneracy.validate();
  return s.str();
}

RegistrationResult registerFeatures(const FeatureSet& source, const FeatureMap& target, const Pose3& initial,
                                    const RegistrationOptions& opt) {
  RegistrationResult res;
  res.T_target_source = initial;
  const std::size_t n_src = (opt.use_edges ? source.edges->size() : 0) + source.planes->size();
  res.source_features = static_cast<int>(n_src);
  if (!initial.matrix().allFinite()) {
    res.reason = "non-finite initial guess";
    return res;
  }
  if (target.empty()) {
    res.reason = "empty target map";
    return res;
  }
  if (static_cast<int>(n_src) < opt.min_correspondences) {
    res.reason = "too few source features";
    return res;
  }
  // Length scale for the rotation: RMS range of the source points.
  double r2 = 0.0;
  for (const auto& p : *source.planes) r2 += p.getVector3fMap().cast<double>().squaredNorm();
  for (const auto& p : *source.edges) r2 += p.getVector3fMap().cast<double>().squaredNorm();
  const double L = std::sqrt(r2 / std::max<double>(1.0, source.planes->size() + source.edges->size()));

  std::unique_ptr<ceres::LossFunction> loss;
  if (opt.loss == RobustLoss::Cauchy) {
    loss.reset(new ceres::CauchyLoss(opt.loss_scale));
  } else {
    loss.reset(new ceres::HuberLoss(opt.loss_scale));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = opt.solver_iterations;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;

  std::vector<Correspondence> cs;
  Pose3 T = initial;
  Pose3 T_searched = initial;
  bool searched_at_final = false;
  Mat6 H = Mat6::Zero();
  double wsq = 0, dof = 0, sq = 0;
  // Initial gates no wider than the final ones: no coarse stage, the final gates from the start.
  const bool schedule = opt.initial_correspondence_distance > opt.max_correspondence_distance ||
                        opt.initial_point_to_plane > opt.max_point_to_plane;
  bool converged_on_these = false;  // the last solve converged on the current correspondences
  for (int it = 0; it < opt.max_iterations; ++it) {
    int ne = 0, np = 0;
    const double half = std::max(1.0, 0.5 * (opt.max_iterations - 1));
    const double f = schedule ? std::min(1.0, it / half) : 1.0;
    auto sched = [f](double a, double b) { return std::exp((1.0 - f) * std::log(a) + f * std::log(b)); };
    const double gate = sched(std::max(opt.initial_correspondence_distance, opt.max_correspondence_distance),
                              opt.max_correspondence_distance);
    const double res_gate = sched(std::max(opt.initial_point_to_plane, opt.max_point_to_plane), opt.max_point_to_plane);
    // Re-find correspondences unless the schedule is done and the pose barely moved since
    // the last search (LOAM re-associates every few iterations, too).
    const Pose3 since = T_searched.inverse() * T;
    const bool reuse = it > 0 && f >= 1.0 && searched_at_final && since.translation().norm() < opt.reuse_translation &&
                       logSO3(since.linear()).norm() < opt.reuse_rotation;
    if (!reuse) {
      const auto ts = Clock::now();
      findCorrespondences(source, target, T, opt, gate, res_gate, &cs, &ne, &np);
      res.search_ms += msSince(ts);
      ++res.searches;
      res.edge_correspondences = ne;
      res.plane_correspondences = np;
      T_searched = T;
      searched_at_final = f >= 1.0;
    }
    // The same correspondences and a converged solve: solving again gives the same optimum.
    if (reuse && converged_on_these) break;
    converged_on_these = false;
    res.iterations = it + 1;
    if (static_cast<int>(cs.size()) < opt.min_correspondences) {
      std::ostringstream s;
      s << "too few correspondences (" << cs.size() << " < " << opt.min_correspondences << ")";
      res.reason = s.str();
      res.T_target_source = initial;
      return res;
    }
    const auto tsolve = Clock::now();
    Eigen::Quaterniond q(T.linear());
    q.normalize();
    double qv[4] = {q.x(), q.y(), q.z(), q.w()};
    double tv[3] = {T.translation().x(), T.translation().y(), T.translation().z()};
    ceres::Problem::Options po;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    problem.AddParameterBlock(qv, 4, new ceres::EigenQuaternionManifold);
    problem.AddParameterBlock(tv, 3);
    for (const auto& c : cs) {
      if (c.plane) {
        problem.AddResidualBlock(new PlaneResidual(c.p, c.n_or_u, c.d), loss.get(), qv, tv);
      } else {
        problem.AddResidualBlock(new LineResidual(c.p, c.a, c.n_or_u), loss.get(), qv, tv);
      }
    }
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    res.solve_ms += msSince(tsolve);
    converged_on_these = summary.termination_type == ceres::CONVERGENCE;
    Pose3 Tn = Pose3::Identity();
    Tn.linear() = Eigen::Quaterniond(qv[3], qv[0], qv[1], qv[2]).normalized().toRotationMatrix();
    Tn.translation() = Vec3(tv[0], tv[1], tv[2]);
    if (!Tn.matrix().allFinite()) {
      res.reason = "non-finite solution";
      res.T_target_source = initial;
      return res;
    }
    H = hessianAt(cs, Tn, *loss, &wsq, &dof, &sq);
    res.analysis = analyseHessian(H, L, opt.degeneracy);
    if (res.analysis.degenerate_count > 0) {
      // Solution remapping: keep the initial guess along the degenerate directions.
      Vec6 delta;
      delta.head<3>() = initial.linear().transpose() * (Tn.translation() - initial.translation());
      delta.tail<3>() = logSO3(initial.linear().transpose() * Tn.linear());
      const Vec6 kept = res.analysis.projector * delta;
      Tn.linear() = initial.linear() * expSO3(kept.tail<3>());
      Tn.translation() = initial.translation() + initial.linear() * kept.head<3>();
      H = hessianAt(cs, Tn, *loss, &wsq, &dof, &sq);
      converged_on_these = false;  // remapped: not the solver's optimum
    }
    const Pose3 step = T.inverse() * Tn;
    T = Tn;
    if (f >= 1.0 && step.translation().norm() < opt.convergence_translation &&
        logSO3(step.linear()).norm() < opt.convergence_rotation) {
      break;
    }
  }
  res.analysis = analyseHessian(H, L, opt.degeneracy);
  const double sigma = std::sqrt(wsq / std::max(1.0, dof - 6.0));
  res.covariance = covarianceFromHessian(res.analysis, sigma, opt.degeneracy);
  res.residual_rms = std::sqrt(sq / std::max<double>(1.0, cs.size()));
  int inliers = 0;
  for (const auto& c : cs) {
    if (residualOf(c, T).norm() < opt.inlier_distance) ++inliers;
  }
  res.inlier_ratio = n_src > 0 ? static_cast<double>(inliers) / static_cast<double>(n_src) : 0.0;
  res.T_target_source = T;
  res.ok = true;
  return res;
}

RegistrationResult registerClouds(const Cloud& source, const Cloud& target, const Pose3& initial,
                                  const RegistrationOptions& opt, double source_voxel, double target_voxel) {
  FeatureSet src;
  src.planes = voxelDownsample(source, source_voxel);
  FeatureMap map;
  map.build(Cloud::Ptr(new Cloud), voxelDownsample(target, target_voxel));
  RegistrationOptions o = opt;
  o.use_edges = false;
  return registerFeatures(src, map, initial, o);
}

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
