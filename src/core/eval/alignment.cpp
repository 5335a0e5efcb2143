#include "dynamic_fusion_slam/core/eval/alignment.h"

#include <Eigen/SVD>

#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

const char* alignmentModeName(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::None: return "none";
    case AlignmentMode::FirstPose: return "first";
    case AlignmentMode::SE3: return "se3";
    case AlignmentMode::Sim3: return "sim3";
  }
  return "unknown";
}

bool parseAlignmentMode(const std::string& name, AlignmentMode* mode) {
  if (name == "none") {
    *mode = AlignmentMode::None;
  } else if (name == "first") {
    *mode = AlignmentMode::FirstPose;
  } else if (name == "se3") {
    *mode = AlignmentMode::SE3;
  } else if (name == "sim3") {
    *mode = AlignmentMode::Sim3;
  } else {
    return false;
  }
  return true;
}

Pose3 Alignment::apply(const Pose3& pose) const {
  Pose3 out = Pose3::Identity();
  out.linear() = rotation * pose.linear();
  out.translation() = apply(Vec3(pose.translation()));
  return out;
}

Alignment umeyama(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, bool with_scale) {
  Alignment a;
  if (src.size() != dst.size()) {
    a.error = "umeyama: point sets differ in size (" + std::to_string(src.size()) + " vs " +
              std::to_string(dst.size()) + ")";
    return a;
  }
  const std::size_t n = src.size();
  if (n < 3) {
    a.error = "umeyama: need at least 3 point pairs, got " + std::to_string(n);
    return a;
  }
  Vec3 mu_x = Vec3::Zero();
  Vec3 mu_y = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (!src[i].allFinite() || !dst[i].allFinite()) {
      a.error = "umeyama: non-finite point at pair " + std::to_string(i);
      return a;
    }
    mu_x += src[i];
    mu_y += dst[i];
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  mu_x *= inv_n;
  mu_y *= inv_n;
  double sigma_x2 = 0.0;
  Mat3 sigma_xy = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 dx = src[i] - mu_x;
    sigma_x2 += dx.squaredNorm();
    sigma_xy += (dst[i] - mu_y) * dx.transpose();
  }
  sigma_x2 *= inv_n;
  sigma_xy *= inv_n;

  const Eigen::JacobiSVD<Mat3> svd(sigma_xy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3& U = svd.matrixU();
  const Mat3& V = svd.matrixV();
  const Vec3 d = svd.singularValues();
  Mat3 S = Mat3::Identity();
  if (U.determinant() * V.determinant() < 0.0) S(2, 2) = -1.0;
  a.rotation = U * S * V.transpose();
  // Rank < 2 of the cross-covariance: points (nearly) collinear, rotation about the line free.
  a.degenerate = !(d(1) > 1e-10 * std::max(d(0), 1e-300));
  if (with_scale) {
    if (!(sigma_x2 > 1e-300)) {
      a.error = "umeyama: source points are identical, scale undefined";
      return a;
    }
    a.scale = (d.asDiagonal() * S).trace() / sigma_x2;
  } else {
    a.scale = 1.0;
  }
  a.translation = mu_y - a.scale * a.rotation * mu_x;
  a.ok = true;
  return a;
}

Alignment alignTrajectories(const Trajectory& gt, const Trajectory& est, AlignmentMode mode) {
  Alignment a;
  if (gt.size() != est.size()) {
    a.error = "alignment: trajectories differ in length";
    return a;
  }
  if (gt.empty()) {
    a.error = "alignment: no matched poses";
    return a;
  }
  switch (mode) {
    case AlignmentMode::None:
      a.ok = true;
      return a;
    case AlignmentMode::FirstPose: {
      const Pose3 t = gt.front().pose * est.front().pose.inverse(Eigen::Isometry);
      a.rotation = t.linear();
      a.translation = t.translation();
      a.ok = true;
      return a;
    }
    case AlignmentMode::SE3:
    case AlignmentMode::Sim3: {
      std::vector<Vec3> src(est.size());
      std::vector<Vec3> dst(gt.size());
      for (std::size_t i = 0; i < gt.size(); ++i) {
        src[i] = est[i].pose.translation();
        dst[i] = gt[i].pose.translation();
      }
      return umeyama(src, dst, mode == AlignmentMode::Sim3);
    }
  }
  a.error = "alignment: unknown mode";
  return a;
}

Trajectory applyAlignment(const Alignment& alignment, const Trajectory& est) {
  Trajectory out = est;
  for (StampedPose& p : out) p.pose = alignment.apply(p.pose);
  return out;
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
