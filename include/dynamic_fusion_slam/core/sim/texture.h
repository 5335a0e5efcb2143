/**
 * @file texture.h
 * @brief Procedural, tileable grey textures (albedo in [0,1]) with a mip pyramid.
 *
 * Generated once from a seeded RNG: multi-octave value noise, blobs, bricks/edges (plenty of
 * corners for FAST/KLT), or smooth low-contrast paint. Sampled by surface coordinates in
 * metres with bilinear filtering at the mip level that matches the pixel footprint.
 *
 * For sampling, every level is also kept in 8x8-texel blocks of 64 bytes (one cache line):
 * a bilinear fetch and the fetches of neighbouring pixels then touch one or two lines,
 * whatever the direction in which the image rows cross the texture.
 */
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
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
  /// Inline: the camera renderer calls it once per pixel.
#if defined(__GNUC__)
  __attribute__((always_inline))
#endif
  inline float sample(double u, double v, double footprint) const;
  int levels() const { return static_cast<int>(levels_.size()); }
  const cv::Mat& level(int k) const { return levels_[k]; }

 private:
  /// Texel (x, y) of a level of side 2^log2n stored in blocks of side 2^bs (bs = min(3, log2n)).
  static std::size_t blockedIndex(int x, int y, int log2n) {
    const int bs = std::min(3, log2n), bm = (1 << bs) - 1;
    return (static_cast<std::size_t>(((y >> bs) << (log2n - bs)) + (x >> bs)) << (2 * bs)) +
           static_cast<std::size_t>(((y & bm) << bs) + (x & bm));
  }
  void buildBlocked();

  std::vector<cv::Mat> levels_;  ///< CV_8UC1 (albedo * 255), square, size res >> k
  std::vector<std::uint8_t> blocked_;     ///< all levels in blockedIndex() order, level k at offset_[k]
  std::vector<std::size_t> offset_;       ///< start of each level in blocked_
  std::vector<int> log2n_;                ///< log2 of each level's side
  double texels_per_metre_ = 1.0;
};

inline float Texture::sample(double u, double v, double footprint) const {
  if (levels_.empty()) return 0.5f;
  // Mip level: footprint in texels of level 0, rounded down to a power of two.
  int level = 0;
  const float texels = static_cast<float>(footprint * texels_per_metre_);
  if (texels >= 2.f) {
    // floor(log2(texels)) from the IEEE-754 exponent bits.
    std::uint32_t bits;
    std::memcpy(&bits, &texels, sizeof bits);
    const int e = static_cast<int>((bits >> 23) & 0xffu) - 127;
    level = std::min(static_cast<int>(levels_.size()) - 1, e);
  }
  const int log2n = log2n_[level];
  const int mask = (1 << log2n) - 1;  // n is a power of two: the mask wraps negative coordinates too
  const std::uint8_t* img = blocked_.data() + offset_[level];
  // Float texel coordinates: exact to ~1e-3 texel up to |coordinate| ~ 16k texels; beyond
  // (or non-finite) the lookup falls back to double to stay exact.
  const double scale = texels_per_metre_ / (1 << level);
  const double fud = u * scale - 0.5, fvd = v * scale - 0.5;
  if (!(std::abs(fud) < 1e15 && std::abs(fvd) < 1e15)) return 0.5f;
  long long iu, iv;
  float tx, ty;
  if (std::abs(fud) < 16384.0 && std::abs(fvd) < 16384.0) {
    const float fu = static_cast<float>(fud), fv = static_cast<float>(fvd);
    int ju = static_cast<int>(fu), jv = static_cast<int>(fv);  // truncation, then floor
    ju -= fu < static_cast<float>(ju) ? 1 : 0;
    jv -= fv < static_cast<float>(jv) ? 1 : 0;
    iu = ju;
    iv = jv;
    tx = fu - static_cast<float>(ju);
    ty = fv - static_cast<float>(jv);
  } else {
    iu = static_cast<long long>(fud) - (fud < 0.0 ? 1 : 0);
    iv = static_cast<long long>(fvd) - (fvd < 0.0 ? 1 : 0);
    tx = static_cast<float>(fud - static_cast<double>(iu));
    ty = static_cast<float>(fvd - static_cast<double>(iv));
  }
  const int x0 = static_cast<int>(iu & mask), y0 = static_cast<int>(iv & mask);
  const int x1 = (x0 + 1) & mask, y1 = (y0 + 1) & mask;
  const float t00 = img[blockedIndex(x0, y0, log2n)], t10 = img[blockedIndex(x1, y0, log2n)];
  const float t01 = img[blockedIndex(x0, y1, log2n)], t11 = img[blockedIndex(x1, y1, log2n)];
  const float a = t00 + (t10 - t00) * tx;
  const float b = t01 + (t11 - t01) * tx;
  return (a + (b - a) * ty) * (1.f / 255.f);
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
