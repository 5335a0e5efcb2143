#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"

#include <algorithm>

namespace dynamic_fusion_slam {
namespace core {

std::vector<std::string> estimatorNames() { return {"dead_reckoning", "sliding_window"}; }

std::string EstimatorOptions::validate() const {
  const auto names = estimatorNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    return "unknown estimator '" + name + "'";
  }
  return name == "sliding_window" ? sliding_window.validate() : dead_reckoning.validate();
}

std::unique_ptr<Estimator> makeEstimator(const EstimatorOptions& options) {
  if (!options.validate().empty()) return nullptr;
  if (options.name == "sliding_window") {
    return std::make_unique<SlidingWindowEstimator>(options.sliding_window);
  }
  return std::make_unique<DeadReckoning>(options.dead_reckoning);
}

}  // namespace core
}  // namespace dynamic_fusion_slam
