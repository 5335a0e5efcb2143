#include "dynamic_fusion_slam/core/sim/fault_schedule.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

const FaultSpec* FaultSchedule::active(FaultKind kind, const std::string& sensor, double t) const {
  if (!std::isfinite(t)) return nullptr;
  for (const FaultSpec& f : faults_)
    if (f.kind == kind && f.sensor == sensor && t >= f.start && t < f.end) return &f;
  return nullptr;
}

void applyGlare(cv::Mat& image, double strength, double cx, double cy) {
  if (image.empty() || image.type() != CV_8UC1 || !(strength > 0.0)) return;
  const double s = std::min(1.0, strength);
  const double radius = 0.6 * std::max(image.cols, image.rows);
  for (int v = 0; v < image.rows; ++v) {
    std::uint8_t* row = image.ptr<std::uint8_t>(v);
    for (int u = 0; u < image.cols; ++u) {
      const double r = std::hypot(u - cx, v - cy) / radius;
      const double flare = 255.0 * s * std::exp(-6.0 * r * r) * 1.6;
      const double veil = 255.0 * 0.45 * s;
      const double g = row[u] * (1.0 - 0.6 * s) + veil + flare;
      row[u] = static_cast<std::uint8_t>(std::min(255.0, g));
    }
  }
}

void applyBlur(cv::Mat& image, double sigma) {
  if (image.empty() || !(sigma > 0.0)) return;
  cv::GaussianBlur(image, image, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
}

void applyOcclusion(cv::Mat& image, double fraction) {
  if (image.empty() || !(fraction > 0.0)) return;
  const int w = std::min(image.cols, static_cast<int>(std::round(std::min(1.0, fraction) * image.cols)));
  if (w <= 0) return;
  cv::Mat roi = image(cv::Rect(0, 0, w, image.rows));
  // A dark, smooth gradient: an out-of-focus object right in front of the lens.
  for (int v = 0; v < roi.rows; ++v) {
    std::uint8_t* row = roi.ptr<std::uint8_t>(v);
    for (int u = 0; u < roi.cols; ++u) row[u] = static_cast<std::uint8_t>(25 + (15 * v) / std::max(1, roi.rows));
  }
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
