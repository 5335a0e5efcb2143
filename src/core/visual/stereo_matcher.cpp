#include "dynamic_fusion_slam/core/visual/stereo_matcher.h"


#include <algorithm>
#include <cstdint>
#include <cmath>
#include <sstream>
#include <vector>

#include <Eigen/Dense>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

std::string StereoMatcherOptions::validate() const {
  std::ostringstream os;
  if (row_search_px < 0) os << "row_search_px must be >= 0; ";
  if (!(lr_check_px > 0.0)) os << "lr_check_px must be > 0; ";
  if (!(min_disparity_px > 0.0)) os << "min_disparity_px must be > 0; ";
  if (!(min_parallax_deg >= 0.0)) os << "min_parallax_deg must be >= 0; ";
  if (!(min_depth_m > 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m))
    os << "depth range must satisfy 0 < min_depth_m < max_depth_m < inf; ";
  if (!(max_depth_spread > 0.0)) os << "max_depth_spread must be > 0; ";
  if (block_size < 3 || block_size % 2 == 0) os << "block_size must be odd and >= 3; ";
  if (search_range_px < 1) os << "search_range_px must be >= 1; ";
  if (guess_radius_px < 1) os << "guess_radius_px must be >= 1; ";
  if (!(disparity_sigma_px >= 0.0)) os << "disparity_sigma_px must be >= 0; ";
  if (!(rgbd_depth_sigma_coeff >= 0.0)) os << "rgbd_depth_sigma_coeff must be >= 0; ";
  if (!(min_block_score > -1.0 && min_block_score < 1.0)) os << "min_block_score must be in (-1,1); ";
  return os.str();
}

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
/// The sub-pixel refinement may move the ZNCC disparity by at most this [px].
constexpr double kMaxRefinementStepPx = 1.0;
}

namespace {

/// Zero-mean template of the bs x bs patch centred at (u, v); returns its norm (0 if flat).
double makeTemplate(const cv::Mat& img, int u, int v, int h, std::vector<float>* t) {
  const int bs = 2 * h + 1;
  t->resize(static_cast<std::size_t>(bs * bs));
  double sum = 0.0;
  for (int r = 0; r < bs; ++r) {
    const std::uint8_t* row = img.ptr<std::uint8_t>(v - h + r) + (u - h);
    for (int c = 0; c < bs; ++c) {
      (*t)[static_cast<std::size_t>(r * bs + c)] = row[c];
      sum += row[c];
    }
  }
  const float mean = static_cast<float>(sum / (bs * bs));
  double ss = 0.0;
  for (float& x : *t) {
    x -= mean;
    ss += static_cast<double>(x) * x;
  }
  return std::sqrt(ss);
}

/// Zero-mean normalised cross-correlation of the template with img's patches centred on row v,
/// columns [c0, c1]; scores[k] belongs to column c0 + k (-1 for flat patches).
void scoreRow(const cv::Mat& img, const std::vector<float>& t, double tnorm, int h, int v,
              int c0, int c1, std::vector<float>* scores) {
  const int bs = 2 * h + 1;
  const double n = bs * bs;
  scores->assign(static_cast<std::size_t>(std::max(0, c1 - c0 + 1)), -1.f);
  for (int c = c0; c <= c1; ++c) {
    double sr = 0.0, srr = 0.0, str = 0.0;
    for (int r = 0; r < bs; ++r) {
      const std::uint8_t* row = img.ptr<std::uint8_t>(v - h + r) + (c - h);
      const float* tr = t.data() + r * bs;
      float a = 0.f, b = 0.f, d = 0.f;
      for (int k = 0; k < bs; ++k) {
        const float x = row[k];
        a += x;
        b += x * x;
        d += tr[k] * x;
      }
      sr += a;
      srr += b;
      str += d;
    }
    const double var = srr - sr * sr / n;
    if (var > 1e-6 && tnorm > 1e-6) (*scores)[static_cast<std::size_t>(c - c0)] =
        static_cast<float>(str / (tnorm * std::sqrt(var)));
  }
}

/// Sub-pixel disparity of the feature (x, y): Lucas-Kanade of the horizontal shift on a
/// slanted plane with gain and offset. The (2h+1)^2 left patch is sampled bilinearly centred
/// on the sub-pixel feature itself (not on its rounded pixel) and fitted by
///   R(x + c - d(c, r), y + r) = a L(x + c, y + r) + b,   d(c, r) = d + sx c + sy r,
/// the right image sampled with the same row fraction. The planar disparity (floor, ceiling,
/// near walls seen at a grazing angle) makes d the centre's disparity whatever the weight of
/// the texture over the patch: with a constant d (fronto-parallel patch, like the ZNCC
/// search), the perspective-compressed far half of a floor patch, richer in gradient, pulled
/// its disparity low (-0.1 px on indoor_hall's floor, test_visual_stereo_depth_bias). A weak
/// prior holds the slant on faint texture. Gauss-Newton from *d; false when it does not
/// converge (last step >= 0.05 px), ends more than max_step from the start or leaves the image.
bool refineDisparity(const cv::Mat& L, const cv::Mat& R, double x, double y, int h, double max_step,
                     double* d) {
  const int bs = 2 * h + 1;
  const int y0 = static_cast<int>(std::floor(y));
  const float fy = static_cast<float>(y - y0);
  const int xl0 = static_cast<int>(std::floor(x));
  const float fxl = static_cast<float>(x - xl0);
  if (y0 - h < 0 || y0 + h + 1 >= L.rows || xl0 - h < 0 || xl0 + h + 1 >= L.cols) return false;
  const std::size_t n = static_cast<std::size_t>(bs * bs);
  std::vector<float> T(n);  // zero-mean left patch
  double tm = 0.0;
  for (int r = 0; r < bs; ++r) {
    const std::uint8_t* la = L.ptr<std::uint8_t>(y0 - h + r) + (xl0 - h);
    const std::uint8_t* lb = L.ptr<std::uint8_t>(y0 - h + r + 1) + (xl0 - h);
    for (int c = 0; c < bs; ++c) {
      const float top = la[c] + fxl * (la[c + 1] - la[c]);
      const float bot = lb[c] + fxl * (lb[c + 1] - lb[c]);
      tm += T[static_cast<std::size_t>(r * bs + c)] = top + fy * (bot - top);
    }
  }
  tm /= static_cast<double>(n);
  for (float& t : T) t -= static_cast<float>(tm);
  double dd = *d, sx = 0.0, sy = 0.0;
  constexpr int kIterations = 10;
  for (int it = 0; it < kIterations; ++it) {
    // Linearised in the increments: R(xr) = gx (delta_d + delta_sx c + delta_sy r) + a T + b,
    // a linear least-squares problem in (delta_d, a, b, delta_sx, delta_sy).
    double A[5][5] = {}, g[5] = {};
    for (int r = 0; r < bs; ++r) {
      const std::uint8_t* ra = R.ptr<std::uint8_t>(y0 - h + r);
      const std::uint8_t* rb = R.ptr<std::uint8_t>(y0 - h + r + 1);
      for (int c = 0; c < bs; ++c) {
        const double xr = x + (c - h) - (dd + sx * (c - h) + sy * (r - h));
        const int x0 = static_cast<int>(std::floor(xr));
        if (x0 < 1 || x0 + 2 >= R.cols) return false;
        const float fx = static_cast<float>(xr - x0);
        float m[4];  // the two rows mixed at columns x0 - 1 .. x0 + 2
        for (int k = 0; k < 4; ++k) m[k] = ra[x0 - 1 + k] + fy * (rb[x0 - 1 + k] - ra[x0 - 1 + k]);
        const float v = m[1] + fx * (m[2] - m[1]);
        const float gx = 0.5f * ((m[2] + fx * (m[3] - m[2])) - (m[0] + fx * (m[1] - m[0])));
        const double j[5] = {gx, T[static_cast<std::size_t>(r * bs + c)], 1.0, gx * (c - h), gx * (r - h)};
        for (int a = 0; a < 5; ++a) {
          g[a] += j[a] * v;
          for (int b = a; b < 5; ++b) A[a][b] += j[a] * j[b];
        }
      }
    }
    Eigen::Matrix<double, 5, 5> M;
    Eigen::Matrix<double, 5, 1> rhs;
    for (int a = 0; a < 5; ++a) {
      rhs(a) = g[a];
      for (int b = a; b < 5; ++b) M(a, b) = M(b, a) = A[a][b];
    }
    const double prior = 1e-2 * A[0][0] / (h * h + 1);
    M(3, 3) += prior;
    M(4, 4) += prior;
    const Eigen::Matrix<double, 5, 1> sol = M.ldlt().solve(rhs);
    if (!sol.allFinite() || !(sol(1) > 0.0)) return false;  // no fit, or a negative gain
    const double delta = std::max(-1.0, std::min(1.0, sol(0)));
    dd += delta;
    sx = std::max(-0.5, std::min(0.5, sx + sol(3)));
    sy = std::max(-0.5, std::min(0.5, sy + sol(4)));
    if (std::abs(dd - *d) > max_step) return false;
    // Converged; or, on the last iteration, still moving but by little (faint texture).
    if (std::abs(delta) < 5e-3 || (it == kIterations - 1 && std::abs(delta) < 0.05)) {
      *d = dd;
      return true;
    }
  }
  return false;
}

}  // namespace

std::vector<DepthResult> StereoMatcher::match(const cv::Mat& L, const cv::Mat& Rimg,
                                              const std::vector<cv::Point2f>& left_pts,
                                              const PinholeIntrinsics& K, double baseline_m,
                                              const std::vector<float>& disparity_guess) const {
  std::vector<DepthResult> out(left_pts.size());
  if (left_pts.empty() || L.empty() || Rimg.empty() || L.size() != Rimg.size() ||
      L.type() != CV_8UC1 || Rimg.type() != CV_8UC1 || !(baseline_m > 0.0))
    return out;
  // Row search: zero-mean normalised cross-correlation (robust to the gain difference of the
  // two cameras) of the left patch at the feature's rounded pixel along the same right row
  // (+-row_search_px rows for a rectification error); the best right patch is searched back
  // along the left row over the same disparities (left-right consistency); sub-pixel by the
  // slanted Lucas-Kanade at the feature's own position (or a parabola through the scores).
  // The point is back-projected at the feature's position with that disparity.
  const int h = options_.block_size / 2;
  const double min_par = options_.min_parallax_deg * kDegToRad;
  std::vector<float> tl, tr, sc, best_row, back;
  for (std::size_t i = 0; i < left_pts.size(); ++i) {
    const int u = static_cast<int>(std::lround(left_pts[i].x));
    const int v = static_cast<int>(std::lround(left_pts[i].y));
    const int rows = options_.row_search_px;
    if (u - h < 0 || v - h - rows < 0 || u + h >= L.cols || v + h + rows >= L.rows) continue;
    int dmin = 0, dmax = std::min(options_.search_range_px, u - h);
    const float g = i < disparity_guess.size() ? disparity_guess[i] : 0.f;
    if (g > 0.f && std::isfinite(g)) {
      dmin = std::max(dmin, static_cast<int>(std::floor(g)) - options_.guess_radius_px);
      dmax = std::min(dmax, static_cast<int>(std::ceil(g)) + options_.guess_radius_px);
    }
    if (dmax - dmin < 2) continue;
    const double tnorm = makeTemplate(L, u, v, h, &tl);
    if (tnorm < 1e-6) continue;
    float best = -2.f;
    int best_d = 0, best_dy = 0;
    for (int dy = -options_.row_search_px; dy <= options_.row_search_px; ++dy) {
      scoreRow(Rimg, tl, tnorm, h, v + dy, u - dmax, u - dmin, &sc);
      for (std::size_t k = 0; k < sc.size(); ++k)
        if (sc[k] > best) {
          best = sc[k];
          best_d = dmax - static_cast<int>(k);  // column u - dmax + k
          best_dy = dy;
          best_row = sc;
        }
    }
    if (!(best >= options_.min_block_score)) continue;
    double sub = 0.0;  // in disparity
    const int k = dmax - best_d;
    if (k > 0 && k + 1 < static_cast<int>(best_row.size())) {
      const double a = best_row[static_cast<std::size_t>(k - 1)];
      const double c = best_row[static_cast<std::size_t>(k + 1)];
      const double den = a - 2.0 * best + c;
      // Column u - d: score(k-1) is disparity d+1.
      if (den < 0.0) sub = -std::max(-0.5, std::min(0.5, 0.5 * (a - c) / den));
    }
    // Left-right check: the right patch searched back along the left row lands on u.
    const int ur = u - best_d;
    if (ur - h < 0) continue;
    const double rnorm = makeTemplate(Rimg, ur, v + best_dy, h, &tr);
    const int bmax = std::min(dmax, L.cols - 1 - h - ur);
    if (bmax < dmin) continue;
    scoreRow(L, tr, rnorm, h, v, ur + dmin, ur + bmax, &back);
    const auto it = std::max_element(back.begin(), back.end());
    const int u_back = ur + dmin + static_cast<int>(it - back.begin());
    if (std::abs(u_back - u) > std::max(1.0, options_.lr_check_px)) continue;
    double disp = best_d + sub;
    // Where the refinement fails (faint texture), the parabola's disparity is kept.
    if (options_.subpixel_lk) {
      double refined = disp;
      if (refineDisparity(L, Rimg, left_pts[i].x, left_pts[i].y, h, kMaxRefinementStepPx, &refined))
        disp = refined;
    }
    if (disp < options_.min_disparity_px) continue;
    const double z = K.fx * baseline_m / disp;
    if (z < options_.min_depth_m || z > options_.max_depth_m) continue;
    // At the feature's own (sub-pixel) position: the refined disparity belongs to it.
    const Vec3 p = K.backProject(left_pts[i].x, left_pts[i].y, z);
    // Parallax: angle between the rays from both camera centres to the point.
    const Vec3 pr = p - Vec3(baseline_m, 0.0, 0.0);
    const double cosang = p.dot(pr) / (p.norm() * pr.norm());
    if (std::acos(std::min(1.0, cosang)) < min_par) continue;
    out[i].ok = true;
    out[i].point = p;
    out[i].disparity = static_cast<float>(disp);
    // dp/dd = -p / d: the depth error lies along the ray.
    const Vec3 dp = p * (options_.disparity_sigma_px / disp);
    out[i].covariance = dp * dp.transpose();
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
    const Vec3 dp = out[i].point * (options_.rgbd_depth_sigma_coeff * z);  // sigma_z / z * p
    out[i].covariance = dp * dp.transpose();
  }
  return out;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
