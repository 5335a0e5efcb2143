// SlidingWindowGraph's measurement-factor record, shared by the files that implement the graph
// (sliding_window_graph.cpp, chain_frames.cpp); not part of the public headers.
#pragma once

#include "dynamic_fusion_slam/core/fusion/sliding_window_graph.h"

#include <ceres/cost_function.h>

#include <map>
#include <memory>
#include <string>

namespace dynamic_fusion_slam {
namespace core {

struct SlidingWindowGraph::Factor {
  /// Relative: nodes ta -> tb, or chain frame `frame` -> node tb when frame >= 0.
  /// Anchored / Absolute: node tb. Decay: nodes ta -> tb. FrameHold: chain frame `frame` alone.
  enum class Type { Relative, Anchored, Absolute, Decay, FrameHold };
  Type type = Type::Relative;
  std::string sensor_id;  ///< empty for the decay prior and the frame hold (never weighted)
  double ta = 0.0;
  double tb = 0.0;
  int frame = -1;
  std::unique_ptr<ceres::CostFunction> cost;
  int dim = 6;
  /// Anchored: the measurement and its covariance (the cost holds them with the anchor).
  Pose3 z = Pose3::Identity();
  Mat6 z_cov = Mat6::Identity();
  /// The weight last applied to it; kept while its sensor has no current weight (a sensor
  /// that stopped reporting does not take back what it measured before).
  double weight = 1.0;

  /// The decay prior and the frame hold: no robust loss, no weight.
  bool unweighted() const { return type == Type::Decay || type == Type::FrameHold; }

  /// The current weight of its sensor when @p weights has one (remembered), else the last one.
  double weightFrom(const std::map<std::string, double>& weights) {
    if (sensor_id.empty()) return 1.0;
    auto it = weights.find(sensor_id);
    if (it != weights.end()) weight = it->second;
    return weight;
  }
};

}  // namespace core
}  // namespace dynamic_fusion_slam
