// Camera renderer: stereo disparity vs depth (geometry and block matching), RGB-D depth vs
// ray casting, depth limits, determinism and bad poses.
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;

namespace {

ScenarioOptions hall(CameraMode mode) {
  ScenarioOptions s = loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml");
  s.camera.mode = mode;
  s.camera.pixel_noise = 0.0;
  s.camera.depth_noise = 0.0;
  s.camera.cx = 320.0;
  s.camera.cy = 240.0;
  s.world.moving_objects = 0;
  return s;
}

/// ZNCC of (2r+1)^2 windows, right window centred at sub-pixel-free integer column ur.
double zncc(const cv::Mat& L, const cv::Mat& R, int u, int v, int ur, int r) {
  double sl = 0, sr = 0, sll = 0, srr = 0, slr = 0;
  int n = 0;
  for (int dv = -r; dv <= r; ++dv)
    for (int du = -r; du <= r; ++du) {
      const double a = L.at<std::uint8_t>(v + dv, u + du), b = R.at<std::uint8_t>(v + dv, ur + du);
      sl += a; sr += b; sll += a * a; srr += b * b; slr += a * b; ++n;
    }
  const double cov = slr - sl * sr / n, vl = sll - sl * sl / n, vr = srr - sr * sr / n;
  return cov / std::sqrt(std::max(vl * vr, 1e-12));
}

}  // namespace

TEST(SimCamera, StereoRightDepthIsConsistentWithDisparity) {
  Simulator sim(hall(CameraMode::Stereo));
  const double t = 4.0;
  const StereoFrame f = sim.stereoFrame(t);
  ASSERT_EQ(f.left.type(), CV_8UC1);
  ASSERT_EQ(f.left.size(), cv::Size(640, 480));
  ASSERT_EQ(f.right.size(), cv::Size(640, 480));
  // Render the right depth directly and check x_left - x_right = fx b / Z.
  CameraRenderer cam(sim.rig().camera, 0.0, 2, 1);
  const Pose3 T_wb = sim.trajectory().pose(t);
  cv::Mat img_r, depth_r;
  cam.render(sim.world(), T_wb * sim.rig().T_base_camera_right(), t, 1.0, img_r, &depth_r);
  const CameraIntrinsics& K = sim.rig().camera;
  int checked = 0, good = 0;
  for (int v = 20; v < 460; v += 11)
    for (int u = 60; u < 620; u += 13) {
      const float Z = f.left_depth.at<float>(v, u);
      if (!std::isfinite(Z)) continue;
      const double X = (u - K.cx) / K.fx * Z;
      const double ur = K.fx * (X - K.baseline) / Z + K.cx;
      EXPECT_NEAR(u - ur, K.fx * K.baseline / Z, 1e-9);
      const int iu = static_cast<int>(std::lround(ur));
      if (iu < 1 || iu >= 639) continue;
      // Skip depth discontinuities (the neighbour pixel sees another surface).
      const float Zr = depth_r.at<float>(v, iu);
      ++checked;
      if (std::isfinite(Zr) && std::abs(Zr - Z) < 0.01 * Z + 0.02) ++good;
    }
  ASSERT_GT(checked, 500);
  EXPECT_GT(static_cast<double>(good) / checked, 0.95);
}

TEST(SimCamera, BlockMatchedDisparityMatchesRenderedDepth) {
  Simulator sim(hall(CameraMode::Stereo));
  const StereoFrame f = sim.stereoFrame(6.0);
  const CameraIntrinsics& K = sim.rig().camera;
  const int r = 5;
  int tested = 0, within = 0;
  for (int v = 40; v < 440; v += 17)
    for (int u = 80; u < 600; u += 19) {
      const float Z = f.left_depth.at<float>(v, u);
      if (!std::isfinite(Z)) continue;
      // Needs texture and constant depth over the window (no occlusion edge).
      cv::Mat win = f.left(cv::Rect(u - r, v - r, 2 * r + 1, 2 * r + 1));
      cv::Scalar mean, sd;
      cv::meanStdDev(win, mean, sd);
      if (sd[0] < 6.0) continue;
      double zmin = 1e9, zmax = 0;
      for (int dv = -r; dv <= r; ++dv)
        for (int du = -r; du <= r; ++du) {
          const float z = f.left_depth.at<float>(v + dv, u + du);
          zmin = std::min<double>(zmin, std::isfinite(z) ? z : 0.0);
          zmax = std::max<double>(zmax, std::isfinite(z) ? z : 1e9);
        }
      if (zmax - zmin > 0.05 * Z) continue;
      const double d_true = K.fx * K.baseline / Z;
      const int d0 = static_cast<int>(std::floor(d_true));
      double best = -2, best_d = 0;
      double scores[9];
      for (int k = 0; k < 9; ++k) {
        const int d = d0 - 4 + k;
        if (u - d - r < 0) { scores[k] = -2; continue; }
        scores[k] = zncc(f.left, f.right, u, v, u - d, r);
        if (scores[k] > best) { best = scores[k]; best_d = d; }
      }
      const int kb = static_cast<int>(best_d) - (d0 - 4);
      if (best < 0.8 || kb <= 0 || kb >= 8) continue;
      // Parabola through the three scores around the peak: sub-pixel disparity.
      const double den = scores[kb - 1] - 2 * scores[kb] + scores[kb + 1];
      const double sub = std::abs(den) > 1e-12 ? 0.5 * (scores[kb - 1] - scores[kb + 1]) / den : 0.0;
      const double d_est = best_d + sub;
      ++tested;
      if (std::abs(d_est - d_true) < 0.5) ++within;
    }
  ASSERT_GT(tested, 100);
  std::printf("block matching: %d of %d points within 0.5 px\n", within, tested);
  EXPECT_GT(static_cast<double>(within) / tested, 0.9) << within << " of " << tested;
}

TEST(SimCamera, RgbdDepthEqualsRayCastAlongOpticalAxis) {
  ScenarioOptions s = hall(CameraMode::Rgbd);
  s.camera.depth_max = 40.0;
  Simulator sim(s);
  const double t = 3.0;
  const RgbdFrame f = sim.rgbdFrame(t);
  ASSERT_EQ(f.depth.type(), CV_32FC1);
  const Pose3 T_wc = sim.trajectory().pose(t) * sim.rig().T_base_camera;
  const CameraIntrinsics& K = sim.rig().camera;
  // The optical axis itself (cx, cy are integers here).
  Ray axis;
  axis.o = T_wc.translation();
  axis.d = T_wc.linear().col(2);
  Hit h;
  ASSERT_TRUE(sim.world().raycast(axis, 1e-4, 200.0, t, h));
  EXPECT_NEAR(f.depth.at<float>(240, 320), h.t, 1e-4 * h.t);
  // Other pixels: depth = range * cos(angle to the axis).
  int n = 0;
  for (int v = 0; v < 480; v += 37)
    for (int u = 0; u < 640; u += 41) {
      const Vec3 dc = Vec3((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0).normalized();
      Ray r;
      r.o = T_wc.translation();
      r.d = T_wc.linear() * dc;
      Hit hh;
      if (!sim.world().raycast(r, 1e-4, 200.0, t, hh)) continue;
      const double z = hh.t * dc.z();
      const float dz = f.depth.at<float>(v, u);
      if (z < s.camera.depth_min || z > s.camera.depth_max) {
        EXPECT_TRUE(std::isnan(dz));
        continue;
      }
      EXPECT_NEAR(dz, z, 2e-4 * z) << u << "," << v;
      ++n;
    }
  EXPECT_GT(n, 100);
}

TEST(SimCamera, DepthOutsideLimitsIsNaN) {
  ScenarioOptions s = hall(CameraMode::Rgbd);
  s.camera.depth_max = 4.0;
  s.camera.depth_noise = 0.01;
  Simulator sim(s);
  const RgbdFrame f = sim.rgbdFrame(3.0);
  int nan = 0, valid = 0;
  for (int v = 0; v < f.depth.rows; ++v)
    for (int u = 0; u < f.depth.cols; ++u) {
      const float z = f.depth.at<float>(v, u);
      if (std::isnan(z)) ++nan;
      else {
        ++valid;
        EXPECT_GE(z, 0.3f);
        EXPECT_LE(z, 4.0f);
      }
    }
  EXPECT_GT(nan, 1000);
  EXPECT_GT(valid, 1000);
}

TEST(SimCamera, SameSeedSameImagesAndTextureIsTrackable) {
  Simulator a(hall(CameraMode::Stereo)), b(hall(CameraMode::Stereo));
  const StereoFrame fa = a.stereoFrame(2.0), fb = b.stereoFrame(2.0);
  EXPECT_EQ(cv::norm(fa.left, fb.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.right, fb.right, cv::NORM_INF), 0.0);
  // Enough contrast for corner detectors: a good share of strong gradients.
  cv::Scalar mean, sd;
  cv::meanStdDev(fa.left, mean, sd);
  EXPECT_GT(sd[0], 15.0);
  EXPECT_GT(mean[0], 30.0);
  EXPECT_LT(mean[0], 220.0);
}

TEST(SimCamera, NonFinitePoseGivesBlackImageWithoutCrash) {
  Simulator sim(hall(CameraMode::Stereo));
  CameraRenderer cam(sim.rig().camera, 2.0, 1, 1);
  Pose3 bad = Pose3::Identity();
  bad.translation() = Vec3(std::nan(""), 0, 0);
  cv::Mat img, depth;
  cam.render(sim.world(), bad, 0.0, 1.0, img, &depth);
  EXPECT_EQ(cv::countNonZero(img), 0);
  EXPECT_TRUE(std::isnan(depth.at<float>(10, 10)));
}
