// Signed depth error of the stereo matcher on the simulator's stereo frames against the rendered
// (exact) depth, split by surface and by the fractional part of the true disparity: written as
// the suspected source of the stereo odometry's roll/pitch drift on corridor; most of that drift
// turned out not to come from the depths (test_visual_sim_consistency).
// Features are those of the front-end: FAST, tracked by KLT at the camera rate (sub-pixel
// positions), topped up and matched every 5th frame as at a keyframe. The truth at a sub-pixel
// position is the bilinear interpolation of the inverse depth (exact on a planar face); pixels
// whose 3x3 neighbourhood is not one plane (depth edges) are skipped. Surfaces: horizontal
// (floor below / ceiling above the camera) and vertical (left / right of the optical axis), by
// the normal of the rendered depth in the world frame.
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "dynamic_fusion_slam/core/visual/feature_tracker.h"
#include "dynamic_fusion_slam/core/visual/stereo_matcher.h"
#include "test_stereo_scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;
namespace v = dynamic_fusion_slam::core::visual;
using dynamic_fusion_slam::test::pinholeOf;

namespace {

enum Surface { kFloor = 0, kCeiling, kLeft, kRight, kCreaseLine, kSurfaces };
const char* const kSurfaceName[kSurfaces] = {"floor", "ceiling", "left", "right", "crease"};
constexpr int kFractionBins = 5;

/// The matches of one group: signed disparity errors (measured - true) [px], relative depth
/// errors and row shifts of the back-projected point; statistics over the inliers (|error| <
/// 1 px: the gross mismatches are the outlier rejection's business, not a bias).
struct Group {
  std::vector<double> err, rel, shift;
  int outliers = 0;
  void add(double e, double r, double s) {
    if (std::abs(e) >= 1.0) {
      ++outliers;
      return;
    }
    err.push_back(e);
    rel.push_back(r);
    shift.push_back(s);
  }
  int n() const { return static_cast<int>(err.size()); }
  static double mean(const std::vector<double>& x) {
    double s = 0.0;
    for (double y : x) s += y;
    return x.empty() ? 0.0 : s / x.size();
  }
  double bias() const { return mean(err); }
  double stddev() const {
    double s = 0.0;
    const double m = bias();
    for (double y : err) s += (y - m) * (y - m);
    return err.size() > 1 ? std::sqrt(s / (err.size() - 1)) : 0.0;
  }
  double median() const {
    std::vector<double> x = err;
    if (x.empty()) return 0.0;
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    return x[x.size() / 2];
  }
  void print(const char* name) const {
    int shifted = 0;
    for (double y : shift) shifted += std::abs(y) > 1e-3 ? 1 : 0;
    std::printf("  %-14s n %5d (+%3d out)  disparity error mean %+.4f median %+.4f sd %.3f px  "
                "depth %+.3f %%  row shift mean %+.3f px (%d)\n",
                name, n(), outliers, bias(), median(), stddev(), 100.0 * mean(rel), mean(shift), shifted);
  }
};

struct DepthBias {
  Group all, fresh, tracked;  ///< all; FAST features (integer pixels); KLT-tracked features
  std::array<Group, kSurfaces> surface;
  std::array<Group, kFractionBins> fraction;  ///< by frac(true disparity)
  int features = 0;
};

enum Truth { kNone, kPlanar, kCrease };

/// Inverse depth at the sub-pixel (x, y) and the normal (camera frame) of the plane there:
/// kPlanar on one plane, kCrease where two faces meet without a depth jump (the inverse depth
/// interpolated across the crease), kNone on a depth jump (> 10 %) or outside the image.
Truth truthAt(const cv::Mat& depth, const v::PinholeIntrinsics& K, double x, double y, double* inv_z,
             Vec3* normal) {
  const int u0 = static_cast<int>(std::floor(x)), v0 = static_cast<int>(std::floor(y));
  if (u0 < 1 || v0 < 1 || u0 + 2 >= depth.cols || v0 + 2 >= depth.rows) return kNone;
  double w[4][4];  // inverse depth of rows v0-1..v0+2, columns u0-1..u0+2
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const float z = depth.at<float>(v0 - 1 + r, u0 - 1 + c);
      if (!std::isfinite(z) || z <= 0.f) return kNone;
      w[r][c] = 1.0 / z;
    }
  // One plane: inverse depth is affine in the pixel; every second difference vanishes.
  const double tol = 1e-3 * w[1][1] + 1e-5;
  bool planar = true;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      if (c + 2 < 4 && std::abs(w[r][c] - 2 * w[r][c + 1] + w[r][c + 2]) > tol) planar = false;
      if (r + 2 < 4 && std::abs(w[r][c] - 2 * w[r + 1][c] + w[r + 2][c]) > tol) planar = false;
      if (c + 1 < 4 && std::abs(w[r][c] - w[r][c + 1]) > 0.1 * w[1][1]) return kNone;
      if (r + 1 < 4 && std::abs(w[r][c] - w[r + 1][c]) > 0.1 * w[1][1]) return kNone;
    }
  const double fx = x - u0, fy = y - v0;
  *inv_z = (1 - fy) * ((1 - fx) * w[1][1] + fx * w[1][2]) + fy * ((1 - fx) * w[2][1] + fx * w[2][2]);
  // The normal from the back-projected neighbours.
  const Vec3 pl = K.backProject(u0 - 1, v0, 1.0 / w[1][0]), pr = K.backProject(u0 + 2, v0, 1.0 / w[1][3]);
  const Vec3 pu = K.backProject(u0, v0 - 1, 1.0 / w[0][1]), pd = K.backProject(u0, v0 + 2, 1.0 / w[3][1]);
  *normal = (pr - pl).cross(pd - pu).normalized();
  return planar ? kPlanar : kCrease;
}

class BiasSink : public SimSink {
 public:
  BiasSink(const Simulator& sim, const v::StereoMatcherOptions& options)
      : sim_(sim), matcher_(options), K_(pinholeOf(sim.rig().camera)) {}
  void onStereo(const StereoFrame& f) override {
    tracker_.track(v::buildPyramid(f.left, tracker_.options().klt_window, tracker_.options().klt_levels));
    if (frame_++ % 5 != 0) return;
    tracker_.detect(f.left);
    const std::vector<v::Track>& tracks = tracker_.tracks();
    const std::vector<cv::Point2f> pts = tracker_.points();
    const double B = sim_.rig().camera.baseline;
    const std::vector<v::DepthResult> d = matcher_.match(f.left, f.right, pts, K_, B);
    const Pose3 T_w_c = sim_.trajectory().pose(f.stamp) * sim_.rig().T_base_camera;
    stats.features += static_cast<int>(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!d[i].ok) continue;
      double inv_z = 0.0;
      Vec3 n;
      const Truth truth = truthAt(f.left_depth, K_, pts[i].x, pts[i].y, &inv_z, &n);
      if (truth == kNone) continue;
      const double d_true = K_.fx * B * inv_z;
      const double e = d[i].disparity - d_true;
      const double rel = d[i].point.z() * inv_z - 1.0;
      const double shift = K_.fy * d[i].point.y() / d[i].point.z() + K_.cy - pts[i].y;
      stats.all.add(e, rel, shift);
      (tracks[i].age == 0 ? stats.fresh : stats.tracked).add(e, rel, shift);
      const Vec3 n_w = T_w_c.linear() * n;
      Surface s;
      if (truth == kCrease) s = kCreaseLine;
      else if (std::abs(n_w.z()) > 0.9) s = (T_w_c.linear() * d[i].point).z() < 0.0 ? kFloor : kCeiling;
      else s = d[i].point.x() < 0.0 ? kLeft : kRight;
      stats.surface[s].add(e, rel, shift);
      const int b = std::min(kFractionBins - 1, static_cast<int>((d_true - std::floor(d_true)) * kFractionBins));
      stats.fraction[static_cast<std::size_t>(b)].add(e, rel, shift);
    }
  }
  DepthBias stats;

 private:
  const Simulator& sim_;
  v::StereoMatcher matcher_;
  v::FeatureTracker tracker_;
  v::PinholeIntrinsics K_;
  int frame_ = 0;
};

DepthBias measure(const std::string& scenario, double duration, const v::StereoMatcherOptions& options) {
  Simulator simulator(dynamic_fusion_slam::test::stereoOnlyScenario(scenario, duration));
  BiasSink sink(simulator, options);
  simulator.run(sink);
  const DepthBias& b = sink.stats;
  std::printf("%s, %.0f s, block %d px: %d of %d features matched with a planar truth\n", scenario.c_str(),
              duration, options.block_size, b.all.n(), b.features);
  b.all.print("all");
  b.fresh.print("FAST (integer)");
  b.tracked.print("KLT (sub-px)");
  for (int s = 0; s < kSurfaces; ++s) b.surface[static_cast<std::size_t>(s)].print(kSurfaceName[s]);
  for (int k = 0; k < kFractionBins; ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "frac %.1f-%.1f", 1.0 * k / kFractionBins, (k + 1.0) / kFractionBins);
    b.fraction[static_cast<std::size_t>(k)].print(name);
  }
  return b;
}

double outlierShare(const Group& g) { return g.outliers / std::max(1.0, 1.0 * (g.n() + g.outliers)); }

// Measured (5 s each; inlier mean / median disparity error [px]):
//   before (ZNCC at the rounded pixel, +-1 row, parabola, point shifted by half the row offset):
//     corridor all -0.033 / -0.005, crease lines -0.047 (152 of 334 taken at a neighbouring row),
//     floor -0.037 / -0.032, 25 % beyond 1 px; indoor_hall all +0.006, floor -0.042 / -0.091
//   after (same row, slanted Lucas-Kanade at the sub-pixel feature):
//     corridor all -0.014 / -0.003, crease -0.023, floor -0.012 / +0.047, 18 % beyond 1 px;
//     indoor_hall all +0.005 / +0.003, floor +0.021 / +0.005, 6 % beyond 1 px.
// About 40 % of the floor matches are off by more than 1 px in both worlds whatever the block
// size (7-21 px): the floors are shiny (view-dependent highlights) and faint; they are
// symmetric in sign (not a bias) and left to the motion estimator's outlier rejection.
TEST(VisualStereoDepthBias, CorridorAndHall) {
  const v::StereoMatcherOptions o;
  const DepthBias c = measure("corridor", 5.0, o);
  const DepthBias h = measure("indoor_hall", 5.0, o);
  ASSERT_GT(c.all.n(), 500);
  ASSERT_GT(h.all.n(), 2000);
  for (const DepthBias* b : {&c, &h}) {
    EXPECT_LT(std::abs(b->all.bias()), 0.02);
    EXPECT_LT(std::abs(b->surface[kCreaseLine].bias()), 0.04);
    EXPECT_LT(std::abs(b->surface[kFloor].bias()), 0.06);
    // The point is back-projected at the feature's own row.
    for (double s : b->all.shift) EXPECT_LT(std::abs(s), 1e-3);
  }
  // indoor_hall's floor (the fronto-parallel patch's bias): -0.09 px median before.
  EXPECT_LT(std::abs(h.surface[kFloor].median()), 0.04);
  EXPECT_LT(std::abs(h.surface[kLeft].bias()) + std::abs(h.surface[kRight].bias()), 0.02);
  EXPECT_LT(outlierShare(c.all), 0.25);
  EXPECT_LT(outlierShare(h.all), 0.1);
}

}  // namespace
