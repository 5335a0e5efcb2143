#include "dynamic_fusion_slam/core/visual/straight_edge.h"

#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

std::string StraightEdgeOptions::validate() const {
  std::ostringstream os;
  if (!(half_length_px >= 4.0)) os << "half_length_px must be >= 4; ";
  if (!(max_offset_px >= 0.0)) os << "max_offset_px must be >= 0; ";
  if (!(max_angle_deg >= 0.0 && max_angle_deg < 45.0)) os << "max_angle_deg must be in [0,45); ";
  if (!(min_contrast >= 0.0)) os << "min_contrast must be >= 0; ";
  if (!(min_t >= 0.0)) os << "min_t must be >= 0; ";
  if (!(min_motion_m > 0.0)) os << "min_motion_m must be > 0; ";
  return os.str();
}

Eigen::Vector2d epipolarDirection(const cv::Point2f& px, const Vec3& v, const PinholeIntrinsics& K,
                                  double min_motion_m) {
  if (!(v.norm() >= min_motion_m)) return Eigen::Vector2d::Zero();
  // Image motion of a point at any depth under the translation v: ((u - cx) vz - fx vx, ...).
  const Eigen::Vector2d d((px.x - K.cx) * v.z() - K.fx * v.x(), (px.y - K.cy) * v.z() - K.fy * v.y());
  const double n = d.norm();
  if (!(n > 1e-9 * (K.fx + K.fy) * v.norm())) return Eigen::Vector2d::Zero();
  return d / n;
}

namespace {

/// Bilinear intensity; false outside.
bool sample(const cv::Mat& img, double x, double y, double* out) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= img.cols || y0 + 1 >= img.rows) return false;
  const double fx = x - x0, fy = y - y0;
  const uchar* r0 = img.ptr<uchar>(y0);
  const uchar* r1 = img.ptr<uchar>(y0 + 1);
  *out = (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  return true;
}

}  // namespace

Eigen::Vector2d straightEdgeDirection(const cv::Mat& mono8, const cv::Point2f& px,
                                      const Eigen::Vector2d& hint, const StraightEdgeOptions& o) {
  if (!o.enabled || mono8.empty() || mono8.type() != CV_8UC1 || !(hint.squaredNorm() > 0.5))
    return Eigen::Vector2d::Zero();
  const double step_angle = 2.0 * M_PI / 180.0;
  const int n_angle = static_cast<int>(std::floor(o.max_angle_deg * M_PI / 180.0 / step_angle));
  const double step_offset = 1.5, across = 1.5, step_along = 2.0;
  const int n_offset = static_cast<int>(std::floor(o.max_offset_px / step_offset));
  const int n_along = static_cast<int>(std::floor(o.half_length_px / step_along));
  const int min_samples = static_cast<int>(std::ceil(0.7 * (2 * n_along + 1)));
  double best = 0.0;
  Eigen::Vector2d best_dir = Eigen::Vector2d::Zero();
  for (int a = -n_angle; a <= n_angle; ++a) {
    const double c = std::cos(a * step_angle), s = std::sin(a * step_angle);
    const Eigen::Vector2d e(c * hint.x() - s * hint.y(), s * hint.x() + c * hint.y());
    const Eigen::Vector2d n(-e.y(), e.x());
    for (int k = -n_offset; k <= n_offset; ++k) {
      double sum = 0.0, sum2 = 0.0;
      int cnt = 0;
      for (int j = -n_along; j <= n_along; ++j) {
        const Eigen::Vector2d q = Eigen::Vector2d(px.x, px.y) + j * step_along * e + k * step_offset * n;
        double hi = 0.0, lo = 0.0;
        if (!sample(mono8, q.x() + across * n.x(), q.y() + across * n.y(), &hi) ||
            !sample(mono8, q.x() - across * n.x(), q.y() - across * n.y(), &lo))
          continue;
        const double d = hi - lo;
        sum += d;
        sum2 += d * d;
        ++cnt;
      }
      if (cnt < min_samples) continue;
      const double mean = sum / cnt;
      const double var = std::max(0.0, sum2 / cnt - mean * mean);
      const double t = std::abs(mean) / std::sqrt(var / cnt + 1e-6);
      if (std::abs(mean) < o.min_contrast || t < o.min_t) continue;
      if (t > best) {
        best = t;
        best_dir = e;
      }
    }
  }
  return best_dir;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
