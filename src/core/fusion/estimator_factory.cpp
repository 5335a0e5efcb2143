#include "dynamic_fusion_slam/core/fusion/estimator_factory.h"

#include <algorithm>

namespace dynamic_fusion_slam {
namespace core {

std::vector<std::string> estimatorNames() { return {"dead_reckoning"}; }

std::string EstimatorOptions::validate() const {
  const auto names = estimatorNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    return "unknown estimator '" + name + "'";
  }
  return dead_reckoning.validate();
}

std::unique_ptr<Estimator> makeEstimator(const EstimatorOptions& options) {
  if (!options.validate().empty()) return nullptr;
  return std::make_unique<DeadReckoning>(options.dead_reckoning);
}

}  // namespace core
}  // namespace dynamic_fusion_slam
