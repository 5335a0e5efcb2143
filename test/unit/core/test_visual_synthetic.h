/**
 * @file test_visual_synthetic.h
 * @brief Test-side renderer for the visual front-end tests: a textured box room ray-cast into
 * pinhole cameras (intensity and depth), so motion and depth are known exactly.
 *
 * World frame = optical convention (x right, y down, z forward) of the camera at the origin.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"
#include "dynamic_fusion_slam/core/visual/camera_model.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <random>

namespace dfs_test {
namespace visual_synth {

using dynamic_fusion_slam::core::Pose3;
using dynamic_fusion_slam::core::Vec3;
using dynamic_fusion_slam::core::visual::PinholeIntrinsics;

/// Random blocky texture with strong corners (rectangles and disks of random grey levels).
inline cv::Mat makeTexture(int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> gray(20, 235), xs(0, width - 1), ys(0, height - 1),
      sz(6, 60);
  cv::Mat tex(height, width, CV_8UC1, cv::Scalar(128));
  for (int i = 0; i < width * height / 900; ++i) {
    const cv::Point c(xs(rng), ys(rng));
    const int s = sz(rng);
    if (i % 3 == 0)
      cv::circle(tex, c, s / 2, cv::Scalar(gray(rng)), cv::FILLED);
    else
      cv::rectangle(tex, cv::Rect(c.x, c.y, s, sz(rng)), cv::Scalar(gray(rng)), cv::FILLED);
  }
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 1.2);
  return tex;
}

/// An axis-aligned box room (camera inside), each wall textured.
struct Room {
  double x_min = -3.0, x_max = 3.0;   ///< side walls [m]
  double y_min = -2.0, y_max = 1.5;   ///< ceiling (y up is negative) and floor [m]
  double z_min = -4.0, z_max = 6.0;   ///< back and front walls [m]
  double texels_per_m = 150.0;
  cv::Mat texture = makeTexture(1500, 1500, 7);
};

/**
 * Ray-casts the room into a camera at T_world_cam. Returns CV_8UC1; *depth (optional) gets
 * CV_32FC1 z-depth in the camera frame [m].
 */
inline cv::Mat render(const Room& room, const PinholeIntrinsics& K, const Pose3& T_world_cam,
                      cv::Mat* depth = nullptr) {
  cv::Mat mapx(K.height, K.width, CV_32FC1), mapy(K.height, K.width, CV_32FC1);
  if (depth) depth->create(K.height, K.width, CV_32FC1);
  const Eigen::Matrix3d R = T_world_cam.linear();
  const Vec3 o = T_world_cam.translation();
  const double lo[3] = {room.x_min, room.y_min, room.z_min};
  const double hi[3] = {room.x_max, room.y_max, room.z_max};
  const double tw = room.texture.cols, th = room.texture.rows;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Vec3 dc((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Vec3 d = R * dc;
      double best = std::numeric_limits<double>::infinity();
      int axis = -1, side = 0;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) continue;
        const double s = ((d[a] > 0 ? hi[a] : lo[a]) - o[a]) / d[a];
        if (s > 0 && s < best) {
          best = s;
          axis = a;
          side = d[a] > 0 ? 1 : 0;
        }
      }
      const Vec3 p = o + best * d;
      const int b = (axis + 1) % 3, c = (axis + 2) % 3;
      // Different texture offsets per wall.
      const double off = 377.0 * (2 * axis + side);
      double tu = std::fmod(p[b] * room.texels_per_m + off, tw);
      double tv = std::fmod(p[c] * room.texels_per_m + 0.5 * off, th);
      if (tu < 0) tu += tw;
      if (tv < 0) tv += th;
      mapx.at<float>(v, u) = static_cast<float>(tu);
      mapy.at<float>(v, u) = static_cast<float>(tv);
      if (depth) depth->at<float>(v, u) = static_cast<float>(best);  // dc.z == 1
    }
  cv::Mat img;
  cv::remap(room.texture, img, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_WRAP);
  return img;
}

/// Rectified intrinsics used by the synthetic tests (640x480, ~78 deg horizontal FOV).
inline PinholeIntrinsics testIntrinsics() {
  PinholeIntrinsics K;
  K.fx = K.fy = 400.0;
  K.cx = 319.5;
  K.cy = 239.5;
  K.width = 640;
  K.height = 480;
  return K;
}

/// A rectified stereo rig (CameraInfo-style P) with the test intrinsics and a baseline [m].
inline dynamic_fusion_slam::core::visual::StereoRig testRig(double baseline = 0.12) {
  using dynamic_fusion_slam::core::visual::CameraCalibration;
  using dynamic_fusion_slam::core::visual::makeCalibration;
  const PinholeIntrinsics K = testIntrinsics();
  CameraCalibration l = makeCalibration(K.width, K.height, K.fx, K.fy, K.cx, K.cy);
  CameraCalibration r = l;
  l.P = {{K.fx, 0, K.cx, 0, 0, K.fy, K.cy, 0, 0, 0, 1, 0}};
  r.P = {{K.fx, 0, K.cx, -K.fx * baseline, 0, K.fy, K.cy, 0, 0, 0, 1, 0}};
  dynamic_fusion_slam::core::visual::StereoRig rig;
  rig.configure(l, r, nullptr);
  return rig;
}

/// Pose with a rotation about the camera's y axis (yaw in optical frame) [rad] and a translation.
inline Pose3 poseYaw(double yaw, const Vec3& t) {
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitY()).toRotationMatrix();
  T.translation() = t;
  return T;
}

/// Rotation angle of a pose [rad].
inline double angleOf(const Pose3& T) { return Eigen::AngleAxisd(T.linear()).angle(); }

}  // namespace visual_synth
}  // namespace dfs_test
