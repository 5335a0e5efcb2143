#include "dynamic_fusion_slam/core/visual/stereo_matcher.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

std::string StereoMatcherOptions::validate() const {
  std::ostringstream os;
  if (!(max_row_error_px > 0.0)) os << "max_row_error_px must be > 0; ";
  if (!(lr_check_px > 0.0)) os << "lr_check_px must be > 0; ";
  if (!(min_disparity_px > 0.0)) os << "min_disparity_px must be > 0; ";
  if (!(min_parallax_deg >= 0.0)) os << "min_parallax_deg must be >= 0; ";
  if (!(min_depth_m > 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m))
    os << "depth range must satisfy 0 < min_depth_m < max_depth_m < inf; ";
  if (!(max_depth_spread > 0.0)) os << "max_depth_spread must be > 0; ";
  if (block_size < 3 || block_size % 2 == 0) os << "block_size must be odd and >= 3; ";
  if (search_range_px < 1) os << "search_range_px must be >= 1; ";
  if (!(min_block_score > -1.0 && min_block_score < 1.0)) os << "min_block_score must be in (-1,1); ";
  return os.str();
}

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

std::vector<DepthResult> StereoMatcher::match(const cv::Mat& L, const cv::Mat& Rimg,
                                              const std::vector<cv::Point2f>& left_pts,
                                              const PinholeIntrinsics& K,
                                              double baseline_m) const {
  std::vector<DepthResult> out(left_pts.size());
  if (left_pts.empty() || L.empty() || Rimg.empty() || L.size() != Rimg.size() ||
      L.type() != CV_8UC1 || Rimg.type() != CV_8UC1 || !(baseline_m > 0.0))
    return out;
  // Row search: normalised cross-correlation (robust to the gain difference of the two
  // cameras) of the left patch along the same right row, +-1 row for rectification error;
  // sub-pixel by a parabola through the scores; then the right patch is searched back along
  // the left row (left-right consistency).
  const int h = options_.block_size / 2;
  const int bs = options_.block_size;
  cv::Mat score, score_back;
  const double min_par = options_.min_parallax_deg * kDegToRad;
  for (std::size_t i = 0; i < left_pts.size(); ++i) {
    const int u = static_cast<int>(std::lround(left_pts[i].x));
    const int v = static_cast<int>(std::lround(left_pts[i].y));
    if (u - h < 0 || v - h - 1 < 0 || u + h >= L.cols || v + h + 1 >= L.rows) continue;
    const int x0 = std::max(0, u - options_.search_range_px - h);
    const int x1 = u + h + 1;  // exclusive; disparity >= 0
    if (x1 - x0 < bs + 2) continue;
    const cv::Mat tmpl = L(cv::Rect(u - h, v - h, bs, bs));
    cv::matchTemplate(Rimg(cv::Rect(x0, v - h - 1, x1 - x0, bs + 2)), tmpl, score,
                      cv::TM_CCOEFF_NORMED);
    double best;
    cv::Point loc;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &loc);
    if (!(best >= options_.min_block_score)) continue;
    const int dy = loc.y - 1;
    if (std::abs(dy) > options_.max_row_error_px) continue;
    double sub = 0.0;
    if (loc.x > 0 && loc.x + 1 < score.cols) {
      const double a = score.at<float>(loc.y, loc.x - 1), c = score.at<float>(loc.y, loc.x + 1);
      const double den = a - 2.0 * best + c;
      if (den < 0.0) sub = std::max(-0.5, std::min(0.5, 0.5 * (a - c) / den));
    }
    const int ur_int = x0 + loc.x + h;
    // Left-right check: the right patch searched along the left row comes back to u.
    if (ur_int - h < 0 || ur_int + h >= Rimg.cols) continue;
    const int bx0 = ur_int - h;
    const int bx1 = std::min(L.cols, ur_int + options_.search_range_px + h + 1);
    if (bx1 - bx0 < bs + 1) continue;
    const cv::Mat tmpl_r = Rimg(cv::Rect(ur_int - h, v + dy - h, bs, bs));
    cv::matchTemplate(L(cv::Rect(bx0, v - h, bx1 - bx0, bs)), tmpl_r, score_back,
                      cv::TM_CCOEFF_NORMED);
    cv::Point loc_b;
    cv::minMaxLoc(score_back, nullptr, nullptr, nullptr, &loc_b);
    if (std::abs(bx0 + loc_b.x + h - u) > std::max(1.0, options_.lr_check_px)) continue;
    const double ur = ur_int + sub + (left_pts[i].x - u);
    const double disp = left_pts[i].x - ur;
    if (disp < options_.min_disparity_px) continue;
    const double z = K.fx * baseline_m / disp;
    if (z < options_.min_depth_m || z > options_.max_depth_m) continue;
    const Vec3 p = K.backProject(left_pts[i].x, left_pts[i].y + 0.5 * dy, z);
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
