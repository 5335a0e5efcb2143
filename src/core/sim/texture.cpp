#include "dynamic_fusion_slam/core/sim/texture.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

namespace {

/// Tileable value noise, sum of octaves with lattice 4, 8, ... up to res/4.
cv::Mat valueNoise(int res, std::mt19937_64& rng) {
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  cv::Mat out(res, res, CV_32FC1, cv::Scalar(0));
  float amp = 1.f, total = 0.f;
  for (int lattice = 4; lattice <= res / 4; lattice *= 2) {
    std::vector<float> g(static_cast<std::size_t>(lattice * lattice));
    for (float& v : g) v = U(rng);
    const float cell = static_cast<float>(res) / lattice;
    for (int r = 0; r < res; ++r) {
      float* row = out.ptr<float>(r);
      const float fy = r / cell;
      const int y0 = static_cast<int>(fy);
      float ty = fy - y0;
      ty = ty * ty * (3.f - 2.f * ty);
      const int ya = y0 % lattice, yb = (y0 + 1) % lattice;
      for (int c = 0; c < res; ++c) {
        const float fx = c / cell;
        const int x0 = static_cast<int>(fx);
        float tx = fx - x0;
        tx = tx * tx * (3.f - 2.f * tx);
        const int xa = x0 % lattice, xb = (x0 + 1) % lattice;
        const float v0 = g[ya * lattice + xa] * (1 - tx) + g[ya * lattice + xb] * tx;
        const float v1 = g[yb * lattice + xa] * (1 - tx) + g[yb * lattice + xb] * tx;
        row[c] += amp * (v0 * (1 - ty) + v1 * ty);
      }
    }
    total += amp;
    amp *= 0.65f;
  }
  out /= total;
  return out;  // roughly in [-1, 1]
}

void wrappedCircle(cv::Mat& img, cv::Point c, int radius, float value) {
  const int n = img.cols;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      cv::circle(img, c + cv::Point(dx * n, dy * n), radius, cv::Scalar(value), cv::FILLED, cv::LINE_AA);
}

void wrappedRect(cv::Mat& img, cv::Rect r, float value, int thickness) {
  const int n = img.cols;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      cv::rectangle(img, r + cv::Point(dx * n, dy * n), cv::Scalar(value), thickness, cv::LINE_8);
}

}  // namespace

Texture Texture::generate(TextureStyle style, double tile_size, double mean, double contrast, std::mt19937_64& rng,
                          int resolution) {
  int res = 16;
  while (res < resolution && res < 4096) res *= 2;
  std::uniform_real_distribution<float> U(0.f, 1.f);
  std::uniform_int_distribution<int> P(0, res - 1);
  cv::Mat img = valueNoise(res, rng);  // [-1, 1]
  switch (style) {
    case TextureStyle::Noise:
      break;
    case TextureStyle::Smooth:
      img *= 0.15f;
      break;
    case TextureStyle::Blobs: {
      img *= 0.4f;
      const int n = 40 + static_cast<int>(U(rng) * 40);
      for (int k = 0; k < n; ++k)
        wrappedCircle(img, cv::Point(P(rng), P(rng)), 3 + static_cast<int>(U(rng) * res / 12), 2.f * U(rng) - 1.f);
      break;
    }
    case TextureStyle::Bricks: {
      img *= 0.25f;
      const int rows = 8, cols = 4;
      const int bh = res / rows, bw = res / cols;
      for (int r = 0; r < rows; ++r) {
        const int shift = (r % 2) * bw / 2;
        for (int c = 0; c < cols; ++c) {
          cv::Rect rect(c * bw + shift, r * bh, bw, bh);
          cv::Mat tmp = img.clone();
          wrappedRect(tmp, rect, 1.6f * U(rng) - 0.8f, cv::FILLED);
          cv::addWeighted(img, 0.5, tmp, 0.5, 0.0, img);
          wrappedRect(img, rect, -1.f, 2);
        }
      }
      break;
    }
    case TextureStyle::Poster: {
      img *= 0.2f;
      const int n = 25;
      for (int k = 0; k < n; ++k) {
        const int w = 4 + P(rng) / 6, h = 4 + P(rng) / 6;
        wrappedRect(img, cv::Rect(P(rng), P(rng), w, h), 2.f * U(rng) - 1.f, U(rng) < 0.6f ? cv::FILLED : 2);
      }
      for (int k = 0; k < 12; ++k)
        wrappedCircle(img, cv::Point(P(rng), P(rng)), 2 + P(rng) / 20, U(rng) < 0.5f ? 1.f : -1.f);
      break;
    }
  }
  Texture t;
  cv::Mat albedo = img * (0.5 * contrast) + mean;
  cv::min(albedo, 1.0, albedo);
  cv::max(albedo, 0.02, albedo);
  t.texels_per_metre_ = res / tile_size;
  // 8-bit storage keeps the textures cache-friendly; sampling rescales to [0,1].
  cv::Mat level = albedo;
  for (;;) {
    cv::Mat u8;
    level.convertTo(u8, CV_8UC1, 255.0);
    t.levels_.push_back(u8);
    if (level.cols <= 4) break;
    cv::Mat half;
    cv::resize(level, half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    level = half;
  }
  t.buildBlocked();
  return t;
}

void Texture::buildBlocked() {
  blocked_.clear();
  offset_.clear();
  log2n_.clear();
  for (const cv::Mat& img : levels_) {
    int log2n = 0;
    while ((1 << log2n) < img.cols) ++log2n;
    offset_.push_back(blocked_.size());
    log2n_.push_back(log2n);
    blocked_.resize(blocked_.size() + static_cast<std::size_t>(img.rows) * img.cols);
    std::uint8_t* out = blocked_.data() + offset_.back();
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) out[blockedIndex(x, y, log2n)] = img.at<std::uint8_t>(y, x);
  }
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
