#include "dynamic_fusion_slam/core/lidar/local_fit.h"

#include <Eigen/Eigenvalues>

#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

namespace {
bool scatter(const Cloud& cloud, const std::vector<int>& idx, Vec3* mean, Mat3* cov) {
  if (idx.empty()) return false;
  Vec3 m = Vec3::Zero();
  for (int i : idx) m += cloud[i].getVector3fMap().cast<double>();
  m /= static_cast<double>(idx.size());
  Mat3 c = Mat3::Zero();
  for (int i : idx) {
    const Vec3 d = cloud[i].getVector3fMap().cast<double>() - m;
    c += d * d.transpose();
  }
  *mean = m;
  *cov = c / static_cast<double>(idx.size());
  return mean->allFinite() && cov->allFinite();
}
}  // namespace

PlaneFit fitPlane(const Cloud& cloud, const std::vector<int>& indices, const LocalFitOptions& opt) {
  PlaneFit f;
  if (indices.size() < 3) return f;
  Vec3 m;
  Mat3 c;
  if (!scatter(cloud, indices, &m, &c)) return f;
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(c);  // closed form for 3x3 (mean-centred, so well conditioned)
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  if (!(ev(1) > 0.0) || !(ev(0) < opt.plane_eigen_ratio * ev(1)) || !(ev(1) > opt.plane_min_spread * ev(2))) {
    return f;
  }
  f.normal = es.eigenvectors().col(0).normalized();
  f.d = -f.normal.dot(m);
  for (int i : indices) {
    if (std::abs(f.normal.dot(cloud[i].getVector3fMap().cast<double>()) + f.d) > opt.plane_max_distance) {
      return f;
    }
  }
  f.ok = true;
  return f;
}

LineFit fitLine(const Cloud& cloud, const std::vector<int>& indices, const LocalFitOptions& opt) {
  LineFit f;
  if (indices.size() < 2) return f;
  Vec3 m;
  Mat3 c;
  if (!scatter(cloud, indices, &m, &c)) return f;
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(c);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (!(ev(2) > 0.0) || !(ev(2) > opt.line_eigen_ratio * ev(1))) return f;
  f.point = m;
  f.direction = es.eigenvectors().col(2).normalized();
  for (int i : indices) {
    const Vec3 d = cloud[i].getVector3fMap().cast<double>() - m;
    if ((d - d.dot(f.direction) * f.direction).norm() > opt.line_max_distance) return f;
  }
  f.ok = true;
  return f;
}

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
