/**
 * @file estimator_factory.h
 * @brief The one place where an estimator name becomes an estimator, used by the fusion
 * nodelet and the offline runner alike, so both always run the same code.
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/dead_reckoning.h"
#include "dynamic_fusion_slam/core/fusion/estimator.h"
#include "dynamic_fusion_slam/core/fusion/sliding_window_estimator.h"

#include <memory>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// Options of every estimator the factory can build.
struct EstimatorOptions {
  /// "dead_reckoning" or "sliding_window" (static fusion is sliding_window with
  /// sliding_window.adaptive = staticFusion()).
  std::string name = "dead_reckoning";
  DeadReckoningOptions dead_reckoning;
  SlidingWindowOptions sliding_window;
  /// Empty when valid (known name, valid sub-options), else what is wrong.
  std::string validate() const;
};

/// Names the factory knows.
std::vector<std::string> estimatorNames();

/// Builds the estimator; nullptr when the options do not validate.
std::unique_ptr<Estimator> makeEstimator(const EstimatorOptions& options);

}  // namespace core
}  // namespace dynamic_fusion_slam
