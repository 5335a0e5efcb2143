/**
 * @file camera_renderer.h
 * @brief Ray-cast pinhole camera: textured, lit grey images and optical-axis depth.
 *
 * The camera frame is an optical frame (z forward, x right, y down); pixel (u, v) looks
 * along ((u - cx)/fx, (v - cy)/fy, 1). Rendering is tiled (16x16 px): each tile queries the
 * world BVH with its frustum once, sorts the candidates by distance and casts every pixel
 * only against them (exact nearest hit). The camera-dependent terms of every primitive are
 * computed once per frame; boxes are cast as their (up to three) faces towards the camera.
 * Shading: albedo (mip-mapped procedural texture, per pixel) times (ambient + point lights
 * with 1/(1 + d^2/r^2) falloff + sun with ground shadow map) plus Blinn-Phong specular on
 * shiny materials, times exposure, plus Gaussian pixel noise. With block_shading, the
 * lighting (not the albedo, depth or sun shadow) is evaluated once per 2x2 pixel block, at
 * the block centre, when the four pixels see the same planar face (off by default: at
 * 320x240 it made the RGB-D odometry of test_visual_rgbd_sim_drift drift 7.7 % instead of 5.7 %).
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/sim_types.h"
#include "dynamic_fusion_slam/core/sim/world.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <random>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

class CameraRenderer {
 public:
  /// pixel_noise: sigma in grey levels; threads: rendering threads (>= 1); block_shading:
  /// light 2x2 blocks on one planar face once (approximate, faster; see the file comment).
  CameraRenderer(const CameraIntrinsics& intrinsics, double pixel_noise, int threads, std::uint64_t seed,
                 bool block_shading = false);

  /// Render the view of optical frame T_world_camera at time t (moving objects at t).
  /// image: CV_8UC1; depth (optional): CV_32FC1 optical-axis depth [m], NaN where nothing
  /// is hit within max_distance.
  void render(const World& world, const Pose3& T_world_camera, double t, double exposure, cv::Mat& image,
              cv::Mat* depth, double max_distance = 200.0);

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }

 private:
  struct FrameContext;
  struct Candidate;
  struct PixelHit;
  void renderTileRow(const FrameContext& ctx, int tile_row, std::vector<int>& scratch,
                     std::vector<Candidate>& order, std::vector<PixelHit>& hits) const;
  /// Nearest hit of pixel (u, v) among the tile's candidates (sorted by distance).
  void castPixel(const FrameContext& ctx, const std::vector<Candidate>& order, int u, int v, PixelHit& out) const;
  /// Grey value before exposure and noise of one pixel, lit at its own point.
  float shadePixel(const FrameContext& ctx, const PixelHit& h) const;
  /// Grey values of a 2x2 block on one planar face, lit once at the block centre.
  void shadeBlock(const FrameContext& ctx, const PixelHit* const h[4], float value[4]) const;
  /// Append the camera-centre-dependent candidates of primitive p (id: static index, or
  /// -1 - mover index) seen from o: one per quad / triangle / curved primitive, and the faces
  /// of a box that face o (all six when o is inside). surface_base + position = face id.
  static void appendCandidates(const Primitive& p, int id, const Vec3& o, int surface_base,
                               std::vector<Candidate>& out);
  /// True when order[0] is a quad that is the nearest hit of every pixel of the tile
  /// [ua, ub] x [va, vb] (inclusive pixel bounds); order sorted by distance.
  bool coversTile(const FrameContext& ctx, const std::vector<Candidate>& order, int ua, int ub, int va,
                  int vb) const;

  CameraIntrinsics intrinsics_;
  int threads_;
  bool block_shading_ = false;
  std::vector<Eigen::Vector3f> dirs_;  ///< unit ray directions in the camera frame, row-major
  std::vector<float> noise_;           ///< N(0, pixel_noise^2) table, size power of two
  std::mt19937_64 rng_;
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
