/**
 * @file fault_schedule.h
 * @brief Which injected faults are active when, and the image-space fault effects.
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/scenario.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

class FaultSchedule {
 public:
  FaultSchedule() = default;
  explicit FaultSchedule(std::vector<FaultSpec> faults) : faults_(std::move(faults)) {}

  /// The first fault of this kind for this sensor active at t (start <= t < end), or nullptr.
  /// sensor: "imu", "lidar", "camera", "wheel" or "world".
  const FaultSpec* active(FaultKind kind, const std::string& sensor, double t) const;
  bool isActive(FaultKind kind, const std::string& sensor, double t) const {
    return active(kind, sensor, t) != nullptr;
  }
  const std::vector<FaultSpec>& faults() const { return faults_; }

 private:
  std::vector<FaultSpec> faults_;
};

/// Lens glare: a veil (contrast loss) plus a saturated radial flare at (cx, cy) [px].
/// strength in (0, 1].
void applyGlare(cv::Mat& image, double strength, double cx, double cy);
/// Defocus / motion blur: Gaussian blur with sigma [px].
void applyBlur(cv::Mat& image, double sigma);
/// Something close to the lens covers the left `fraction` of the image (dark, untextured).
void applyOcclusion(cv::Mat& image, double fraction);

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
