/**
 * @file texture.h
 * @brief Procedural, tileable grey textures (albedo in [0,1]) with a mip pyramid.
 *
 * Generated once from a seeded RNG: multi-octave value noise, blobs, bricks/edges (plenty of
 * corners for FAST/KLT), or smooth low-contrast paint. Sampled by surface coordinates in
 * metres with bilinear filtering at the mip level that matches the pixel footprint.
 */
#pragma once

#include <opencv2/core.hpp>

#include <random>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

enum class TextureStyle { Noise, Blobs, Bricks, Smooth, Poster };

class Texture {
 public:
  Texture() = default;
  /// tile_size: metres covered by one tile; mean/contrast: albedo mean and spread.
  static Texture generate(TextureStyle style, double tile_size, double mean, double contrast,
                          std::mt19937_64& rng, int resolution = 256);
  /// Albedo at surface coordinates (u, v) [m]; footprint = metres covered by one pixel.
  float sample(double u, double v, double footprint) const;
  int levels() const { return static_cast<int>(levels_.size()); }
  const cv::Mat& level(int k) const { return levels_[k]; }

 private:
  std::vector<cv::Mat> levels_;  ///< CV_8UC1 (albedo * 255), square, size res >> k
  double texels_per_metre_ = 1.0;
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
