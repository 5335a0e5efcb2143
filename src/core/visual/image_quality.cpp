#include "dynamic_fusion_slam/core/visual/image_quality.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

std::string ImageQualityOptions::validate() const {
  std::ostringstream os;
  if (blur_max_width < 32) os << "blur_max_width must be >= 32; ";
  if (sample_stride < 1 || sample_stride > 16) os << "sample_stride must be in [1, 16]; ";
  return os.str();
}

namespace {

struct Histogram {
  std::array<double, 256> bins{};
  double count = 0.0;
  double sum = 0.0;
};

Histogram histogram(const cv::Mat& mono8, int stride) {
  Histogram h;
  std::array<std::uint32_t, 256> counts{};
  for (int r = 0; r < mono8.rows; r += stride) {
    const std::uint8_t* row = mono8.ptr<std::uint8_t>(r);
    for (int c = 0; c < mono8.cols; c += stride) ++counts[row[c]];
  }
  for (int i = 0; i < 256; ++i) {
    h.bins[i] = counts[i];
    h.count += counts[i];
    h.sum += static_cast<double>(counts[i]) * i;
  }
  return h;
}

double entropyOf(const Histogram& h) {
  if (h.count <= 0.0) return 0.0;
  double e = 0.0;
  for (double b : h.bins)
    if (b > 0.0) {
      const double p = b / h.count;
      e -= p * std::log2(p);
    }
  return e;
}

}  // namespace

double imageEntropy(const cv::Mat& mono8, int stride) {
  if (mono8.empty() || mono8.type() != CV_8UC1) return 0.0;
  return entropyOf(histogram(mono8, std::max(1, stride)));
}

double laplacianVariance(const cv::Mat& mono8) {
  if (mono8.empty() || mono8.type() != CV_8UC1) return 0.0;
  cv::Mat lap;
  cv::Laplacian(mono8, lap, CV_16S, 1);
  cv::Scalar mean, stddev;
  cv::meanStdDev(lap, mean, stddev);
  return stddev[0] * stddev[0];
}

std::uint64_t imageHash(const cv::Mat& image) {
  std::uint64_t h = 1469598103934665603ULL;
  constexpr std::uint64_t kPrime = 1099511628211ULL;
  if (image.empty()) return h;
  const std::size_t row_bytes = image.cols * image.elemSize();
  for (int r = 0; r < image.rows; ++r) {
    const std::uint8_t* p = image.ptr<std::uint8_t>(r);
    std::size_t i = 0;
    for (; i + 8 <= row_bytes; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + i, 8);
      h = (h ^ w) * kPrime;
    }
    for (; i < row_bytes; ++i) h = (h ^ p[i]) * kPrime;
  }
  return h;
}

double featureCoverage(const std::vector<cv::Point2f>& points, cv::Size size, int rows, int cols) {
  if (rows <= 0 || cols <= 0 || size.width <= 0 || size.height <= 0) return 0.0;
  std::vector<char> occupied(static_cast<std::size_t>(rows * cols), 0);
  int n = 0;
  for (const cv::Point2f& p : points) {
    if (!(p.x >= 0.f && p.y >= 0.f && p.x < size.width && p.y < size.height)) continue;
    const int c = std::min(cols - 1, static_cast<int>(p.x * cols / size.width));
    const int r = std::min(rows - 1, static_cast<int>(p.y * rows / size.height));
    char& o = occupied[static_cast<std::size_t>(r * cols + c)];
    if (!o) {
      o = 1;
      ++n;
    }
  }
  return static_cast<double>(n) / (rows * cols);
}

ImageQuality ImageQualityAnalyzer::analyze(const cv::Mat& mono8) {
  ImageQuality q;
  if (mono8.empty() || mono8.type() != CV_8UC1) return q;
  const Histogram h = histogram(mono8, options_.sample_stride);
  q.entropy_bits = entropyOf(h);
  q.mean = h.count > 0 ? h.sum / h.count : 0.0;
  double sat = 0.0, black = 0.0;
  for (int i = kSaturatedLevel; i < 256; ++i) sat += h.bins[i];
  for (int i = 0; i <= kBlackLevel; ++i) black += h.bins[i];
  q.saturated_share = h.count > 0 ? sat / h.count : 0.0;
  q.black_share = h.count > 0 ? black / h.count : 0.0;
  if (mono8.cols > options_.blur_max_width) {
    cv::Mat small;
    const double s = static_cast<double>(options_.blur_max_width) / mono8.cols;
    cv::resize(mono8, small, cv::Size(), s, s, cv::INTER_AREA);
    q.blur = laplacianVariance(small);
  } else {
    q.blur = laplacianVariance(mono8);
  }
  q.hash = imageHash(mono8);
  if (has_previous_) {
    q.mean_change = q.mean - previous_mean_;
    q.frozen = q.hash == previous_hash_;
  }
  has_previous_ = true;
  previous_mean_ = q.mean;
  previous_hash_ = q.hash;
  return q;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
