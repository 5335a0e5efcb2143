#include "dynamic_fusion_slam/core/visual/stereo_matcher.h"

#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

std::string StereoMatcherOptions::validate() const {
  std::ostringstream os;
  if (klt_window < 5 || klt_window % 2 == 0) os << "klt_window must be odd and >= 5; ";
  if (klt_levels < 0 || klt_levels > 6) os << "klt_levels must be in [0,6]; ";
  if (!(max_row_error_px > 0.0)) os << "max_row_error_px must be > 0; ";
  if (!(lr_check_px > 0.0)) os << "lr_check_px must be > 0; ";
  if (!(min_disparity_px > 0.0)) os << "min_disparity_px must be > 0; ";
  if (!(min_parallax_deg >= 0.0)) os << "min_parallax_deg must be >= 0; ";
  if (!(min_depth_m > 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m))
    os << "depth range must satisfy 0 < min_depth_m < max_depth_m < inf; ";
  if (!(max_depth_spread > 0.0)) os << "max_depth_spread must be > 0; ";
  return os.str();
}

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

std::vector<DepthResult> StereoMatcher::match(const Pyramid& left, const Pyramid& right,
                                              const std::vector<cv::Point2f>& left_pts,
                                              const PinholeIntrinsics& K, double baseline_m,
                                              const std::vector<float>& disparity_guess) const {
  std::vector<DepthResult> out(left_pts.size());
  if (left_pts.empty() || left.empty() || right.empty() || left.size != right.size ||
      !(baseline_m > 0.0))
    return out;
  std::vector<cv::Point2f> rp(left_pts.size()), back;
  for (std::size_t i = 0; i < left_pts.size(); ++i) {
    const float g = (i < disparity_guess.size() && disparity_guess[i] > 0.f) ? disparity_guess[i]
                                                                              : 0.f;
    rp[i] = left_pts[i] - cv::Point2f(g, 0.f);
  }
  std::vector<uchar> st_f, st_b;
  std::vector<float> err;
  const cv::Size win(options_.klt_window, options_.klt_window);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  cv::calcOpticalFlowPyrLK(left.levels, right.levels, left_pts, rp, st_f, err, win,
                           options_.klt_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  back = left_pts;
  cv::calcOpticalFlowPyrLK(right.levels, left.levels, rp, back, st_b, err, win,
                           options_.klt_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  const double min_par = options_.min_parallax_deg * kDegToRad;
  for (std::size_t i = 0; i < left_pts.size(); ++i) {
    if (!st_f[i] || !st_b[i]) continue;
    const cv::Point2f& l = left_pts[i];
    const cv::Point2f& r = rp[i];
    if (!std::isfinite(r.x) || !std::isfinite(r.y)) continue;
    if (std::abs(r.y - l.y) > options_.max_row_error_px) continue;
    const cv::Point2f d = back[i] - l;
    if (std::sqrt(d.dot(d)) > options_.lr_check_px) continue;
    const double disp = l.x - r.x;
    if (disp < options_.min_disparity_px) continue;
    const double z = K.fx * baseline_m / disp;
    if (z < options_.min_depth_m || z > options_.max_depth_m) continue;
    const Vec3 p = K.backProject(l.x, 0.5 * (l.y + r.y), z);
    // Parallax: angle between the rays from both camera centres to the point.
    const Vec3 pr = p - Vec3(baseline_m, 0.0, 0.0);
    const double cosang = p.dot(pr) / (p.norm() * pr.norm());
    if (std::acos(std::min(1.0, cosang)) < min_par) continue;
    out[i].ok = true;
    out[i].point = p;
    out[i].disparity = static_cast<float>(disp);
  }
  return out;
}

std::vector<DepthResult> StereoMatcher::lookupDepth(const cv::Mat& depth_m,
                                                    const std::vector<cv::Point2f>& pts,
                                                    const PinholeIntrinsics& K) const {
  std::vector<DepthResult> out(pts.size());
  if (depth_m.empty() || depth_m.type() != CV_32FC1) return out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int u = static_cast<int>(std::lround(pts[i].x));
    const int v = static_cast<int>(std::lround(pts[i].y));
    if (u < 1 || v < 1 || u >= depth_m.cols - 1 || v >= depth_m.rows - 1) continue;
    const float z = depth_m.at<float>(v, u);
    if (!std::isfinite(z) || z < options_.min_depth_m || z > options_.max_depth_m) continue;
    float zmin = z, zmax = z;
    bool hole = false;
    for (int dv = -1; dv <= 1 && !hole; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const float w = depth_m.at<float>(v + dv, u + du);
        if (!std::isfinite(w) || w <= 0.f) {
          hole = true;
          break;
        }
        zmin = std::min(zmin, w);
        zmax = std::max(zmax, w);
      }
    if (hole || (zmax - zmin) > options_.max_depth_spread * z) continue;
    out[i].ok = true;
    out[i].point = K.backProject(pts[i].x, pts[i].y, z);
  }
  return out;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
