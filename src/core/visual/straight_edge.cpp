#include "dynamic_fusion_slam/core/visual/straight_edge.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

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
  if (!(min_side_t >= 0.0)) os << "min_side_t must be >= 0; ";
  if (!(min_motion_m > 0.0)) os << "min_motion_m must be > 0; ";
  return os.str();
}

Eigen::Vector2d epipolarDirection(const cv::Point2f& px, const Vec3& v, const PinholeIntrinsics& K,
                                  double min_motion_m) {
  if (!(v.norm() >= min_motion_m)) return Eigen::Vector2d::Zero();
  // Image motion of a point at any depth under the translation v: ((u - cx) vz - fx vx, ...).
  const Eigen::Vector2d d((px.x - K.cx) * v.z() - K.fx * v.x(),
                          (px.y - K.cy) * v.z() - K.fy * v.y());
  const double n = d.norm();
  if (!(n > 1e-9 * (K.fx + K.fy) * v.norm())) return Eigen::Vector2d::Zero();
  return d / n;
}

namespace {

/// Bilinear intensity between the pixel @p p0 and its right, lower and lower-right neighbours.
inline float bilinear(const uchar* p0, std::size_t stride, float fx, float fy) {
  const uchar* p1 = p0 + stride;
  return (1 - fy) * ((1 - fx) * p0[0] + fx * p0[1]) + fy * ((1 - fx) * p1[0] + fx * p1[1]);
}

/// Bilinear intensity; false outside.
bool sample(const cv::Mat& img, float x, float y, float* out) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= img.cols || y0 + 1 >= img.rows) return false;
  *out = bilinear(img.ptr<uchar>(y0) + x0, img.step[0], x - x0, y - y0);
  return true;
}

/// Mean of @p sum over @p n samples over its standard error (from @p sum2).
double tStatistic(double sum, double sum2, int n) {
  const double mean = sum / n;
  const double var = std::max(0.0, sum2 / n - mean * mean);
  return std::abs(mean) / std::sqrt(var / n + 1e-6);
}

}  // namespace

Eigen::Vector2d straightEdgeDirection(const cv::Mat& mono8, const cv::Point2f& px,
                                      const Eigen::Vector2d& hint, const StraightEdgeOptions& o) {
  if (!o.enabled || mono8.empty() || mono8.type() != CV_8UC1 || !(hint.squaredNorm() > 0.5))
    return Eigen::Vector2d::Zero();
  const double step_angle = 2.0 * M_PI / 180.0;
  const int n_angle = static_cast<int>(std::floor(o.max_angle_deg * M_PI / 180.0 / step_angle));
  // A strip along the hint, sampled once: rows 1.5 px apart across it, columns every 2 px along
  // it. A line at angle a off the hint is the strip sheared by sin(a) (rows interpolated per
  // column). The step at offset k is row(k + 1) - row(k - 1); the slopes beside it (kSide rows
  // out) tell a step from a ramp.
  const double step_offset = 1.5, step_along = 2.0;
  constexpr int kSide = 2;
  const int n_offset = static_cast<int>(std::floor(o.max_offset_px / step_offset));
  const int n_along = static_cast<int>(std::floor(o.half_length_px / step_along));
  const int n_cols = 2 * n_along + 1;
  const double max_angle = n_angle * step_angle;
  const int max_shear =
      static_cast<int>(std::ceil(n_along * step_along * std::sin(max_angle) / step_offset));
  const int half_rows = n_offset + kSide + 1 + max_shear + 1;
  const int n_rows = 2 * half_rows + 1;
  const int min_samples = static_cast<int>(std::ceil(0.7 * n_cols));
  const Eigen::Vector2d h = hint.normalized();
  const Eigen::Vector2d n0(-h.y(), h.x());
  std::vector<float> strip(static_cast<std::size_t>(n_rows * n_cols));
  std::vector<char> valid(static_cast<std::size_t>(n_cols));
  int n_valid = 0;
  const Eigen::Vector2d origin =
      Eigen::Vector2d(px.x, px.y) - n_along * step_along * h - half_rows * step_offset * n0;
  const Eigen::Vector2d du = step_along * h, dv = step_offset * n0;
  // The strip inside the image (its four corners are): no bounds check per sample.
  const Eigen::Vector2d far = origin + (n_cols - 1) * du + (n_rows - 1) * dv;
  auto inside = [&](const Eigen::Vector2d& p) {
    return p.x() >= 0.0 && p.y() >= 0.0 && p.x() < mono8.cols - 1 && p.y() < mono8.rows - 1;
  };
  if (inside(origin) && inside(far) && inside(origin + (n_cols - 1) * du) &&
      inside(origin + (n_rows - 1) * dv)) {
    const float ux = static_cast<float>(du.x()), uy = static_cast<float>(du.y());
    const float vx = static_cast<float>(dv.x()), vy = static_cast<float>(dv.y());
    const std::size_t stride = mono8.step[0];
    const uchar* base = mono8.data;
    for (int r = 0; r < n_rows; ++r) {
      const float x0 = static_cast<float>(origin.x()) + r * vx;
      const float y0 = static_cast<float>(origin.y()) + r * vy;
      float* out = &strip[static_cast<std::size_t>(r * n_cols)];
      for (int j = 0; j < n_cols; ++j) {
        const float x = x0 + j * ux, y = y0 + j * uy;
        const int xi = static_cast<int>(x), yi = static_cast<int>(y);
        out[j] = bilinear(base + yi * stride + xi, stride, x - xi, y - yi);
      }
    }
    std::fill(valid.begin(), valid.end(), 1);
    n_valid = n_cols;
  } else {
    for (int j = 0; j < n_cols; ++j) {
      const Eigen::Vector2d q = origin + j * du;
      bool ok = true;
      for (int r = 0; r < n_rows && ok; ++r) {
        const float x = static_cast<float>(q.x() + r * dv.x());
        const float y = static_cast<float>(q.y() + r * dv.y());
        ok = sample(mono8, x, y, &strip[static_cast<std::size_t>(r * n_cols + j)]);
      }
      valid[static_cast<std::size_t>(j)] = ok;
      n_valid += ok;
    }
  }
  if (n_valid < min_samples) return Eigen::Vector2d::Zero();
  // Rows -(n_offset + kSide + 1) .. n_offset + kSide + 1 of the sheared strip, per column.
  const int half_used = n_offset + kSide + 1;
  const int n_used = 2 * half_used + 1;
  std::vector<float> rows(static_cast<std::size_t>(n_used * n_cols));
  std::vector<double> row_sum(static_cast<std::size_t>(n_used));
  std::vector<int> shift(static_cast<std::size_t>(n_cols));
  std::vector<float> frac(static_cast<std::size_t>(n_cols));
  auto at = [&](int r, int j) {
    return rows[static_cast<std::size_t>((r + half_used) * n_cols + j)];
  };
  auto row_sum_at = [&](int r) { return row_sum[static_cast<std::size_t>(r + half_used)]; };
  double best = 0.0;
  Eigen::Vector2d best_dir = Eigen::Vector2d::Zero();
  for (int a = -n_angle; a <= n_angle; ++a) {
    const double sa = std::sin(a * step_angle);
    for (int j = 0; j < n_cols; ++j) {
      const double shear = (j - n_along) * step_along * sa / step_offset;
      const int i0 = static_cast<int>(std::floor(shear));
      shift[static_cast<std::size_t>(j)] = (i0 - half_used + half_rows) * n_cols + j;
      frac[static_cast<std::size_t>(j)] = static_cast<float>(shear - i0);
    }
    for (int r = 0; r < n_used; ++r) {
      float* out = &rows[static_cast<std::size_t>(r * n_cols)];
      double sum = 0.0;
      for (int j = 0; j < n_cols; ++j) {
        const int from = r * n_cols + shift[static_cast<std::size_t>(j)];
        const float* src = &strip[static_cast<std::size_t>(from)];
        const float f = frac[static_cast<std::size_t>(j)];
        out[j] = (1.f - f) * src[0] + f * src[n_cols];
        if (valid[static_cast<std::size_t>(j)]) sum += out[j];
      }
      row_sum[static_cast<std::size_t>(r)] = sum;
    }
    for (int k = -n_offset; k <= n_offset; ++k) {
      // The mean step over the valid columns, from the row sums: most offsets end here.
      const double step = (row_sum_at(k + 1) - row_sum_at(k - 1)) / n_valid;
      if (std::abs(step) < o.min_contrast) continue;
      double sum = 0.0, sum2 = 0.0, lo = 0.0, lo2 = 0.0, hi = 0.0, hi2 = 0.0;
      for (int j = 0; j < n_cols; ++j) {
        if (!valid[static_cast<std::size_t>(j)]) continue;
        const double d = at(k + 1, j) - at(k - 1, j);
        const double dl = d - (at(k + 1 - kSide, j) - at(k - 1 - kSide, j));
        const double dh = d - (at(k + 1 + kSide, j) - at(k - 1 + kSide, j));
        sum += d;
        sum2 += d * d;
        lo += dl;
        lo2 += dl * dl;
        hi += dh;
        hi2 += dh * dh;
      }
      const double t = tStatistic(sum, sum2, n_valid);
      if (t < o.min_t) continue;
      // A step, not a ramp: on at least one side the intensity is flat compared with the step.
      if (o.min_side_t > 0.0) {
        const double t_lo = lo * step > 0.0 ? tStatistic(lo, lo2, n_valid) : 0.0;
        const double t_hi = hi * step > 0.0 ? tStatistic(hi, hi2, n_valid) : 0.0;
        if (std::max(t_lo, t_hi) < o.min_side_t) continue;
      }
      if (t > best) {
        best = t;
        best_dir = std::cos(a * step_angle) * h + sa * n0;
      }
    }
  }
  return best_dir;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
