/**
 * @file image_quality.h
 * @brief Per-image quality figures (entropy, illumination, blur, saturation, frozen frames,
 * feature coverage) and the thresholds at which the fusion should stop trusting vision.
 *
 * All figures are computed on the 8-bit mono image (values 0..255). The thresholds below are
 * shared with the fusion: a figure past its threshold means "vision degraded".
 */
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

/// Entropy [bits] of the 256-bin histogram below which the image carries too little texture.
/// (A textured indoor image has 6.5-7.5 bits; x0.05 darkness or a large glare patch < 5.)
constexpr double kMinEntropyBits = 5.0;
/// Mean intensity below which the image is "dark" [0..255].
constexpr double kMinIlluminationMean = 25.0;
/// Mean intensity above which the image is "overexposed" [0..255].
constexpr double kMaxIlluminationMean = 230.0;
/// |Change of mean intensity| to the previous frame that counts as an illumination jump.
constexpr double kMaxIlluminationChange = 40.0;
/// Variance of the Laplacian below which the image is "blurred" (computed at <= 640 px width).
constexpr double kMinBlurVariance = 30.0;
/// Share of saturated pixels (>= kSaturatedLevel) above which the image has glare.
/// Measured on the simulator's views of the three scenarios: clean frames saturate at most
/// ~3 % (indoor_hall's lamps and shiny racks; 0 % outdoors and in the corridor); the scenario
/// glare of strength 0.8 saturates 21-30 % (27 % and more in indoor_hall_faults' window),
/// strength 1.0 29-35 %, strength 0.5 5-9 % (a veil rather than a flare). 0.15 flags every
/// glare of strength >= 0.8 with a 1.4x margin and stays ~5x above clean frames. (It was
/// 0.25, which missed the 0.8 glare of indoor_hall_faults.yaml.)
constexpr double kMaxSaturatedShare = 0.15;
/// Share of grid cells holding a tracked feature below which coverage is too poor.
constexpr double kMinFeatureCoverage = 0.3;
/// Pixel value counted as saturated / as black.
constexpr int kSaturatedLevel = 250;
constexpr int kBlackLevel = 5;
/// Share of black (or saturated) pixels at which an image is rejected outright as black
/// (or white): nothing can be tracked in it.
constexpr double kRejectUniformShare = 0.95;

/// The figures of one image.
struct ImageQuality {
  double entropy_bits = 0.0;        ///< Shannon entropy of the 256-bin histogram [bits, 0..8]
  double mean = 0.0;                ///< mean intensity [0..255]
  double mean_change = 0.0;         ///< mean minus the previous image's mean (0 for the first)
  double blur = 0.0;                ///< variance of the Laplacian (low = blurred)
  double saturated_share = 0.0;     ///< share of pixels >= kSaturatedLevel
  double black_share = 0.0;         ///< share of pixels <= kBlackLevel
  bool frozen = false;              ///< identical to the previous image (same 64-bit hash)
  std::uint64_t hash = 0;           ///< 64-bit FNV-1a hash of the pixels (8 bytes a step)

  bool dark() const { return mean < kMinIlluminationMean; }
  bool glare() const { return saturated_share > kMaxSaturatedShare; }
  bool blurred() const { return blur < kMinBlurVariance; }
  bool lowTexture() const { return entropy_bits < kMinEntropyBits; }
  /// True for an image to reject outright (all black or all white).
  bool uniform() const {
    return black_share >= kRejectUniformShare || saturated_share >= kRejectUniformShare;
  }
};

/// Options of the analyser.
struct ImageQualityOptions {
  /// Images wider than this are downscaled (INTER_AREA) before the blur measure, so that the
  /// figure does not depend on the resolution much. [px]
  int blur_max_width = 640;
  /// Pixel stride of the histogram and mean (1 = every pixel).
  int sample_stride = 2;
  std::string validate() const;
};

/**
 * Computes ImageQuality per image; remembers the previous image's mean and hash for the
 * change and the frozen flag.
 */
class ImageQualityAnalyzer {
 public:
  explicit ImageQualityAnalyzer(const ImageQualityOptions& options = ImageQualityOptions())
      : options_(options) {}
  /// Figures of an 8-bit mono image (CV_8UC1, non-empty) and update of the history.
  ImageQuality analyze(const cv::Mat& mono8);
  /// Forget the previous image.
  void reset() { has_previous_ = false; }

 private:
  ImageQualityOptions options_;
  bool has_previous_ = false;
  double previous_mean_ = 0.0;
  std::uint64_t previous_hash_ = 0;
};

/// Shannon entropy [bits] of the 256-bin histogram of an 8-bit mono image.
double imageEntropy(const cv::Mat& mono8, int stride = 1);
/// Variance of the 3x3 Laplacian of an 8-bit mono image.
double laplacianVariance(const cv::Mat& mono8);
/// 64-bit FNV-1a hash of the pixel bytes.
std::uint64_t imageHash(const cv::Mat& image);
/// Share in [0,1] of rows x cols grid cells containing at least one of the points.
double featureCoverage(const std::vector<cv::Point2f>& points, cv::Size size, int rows, int cols);

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
