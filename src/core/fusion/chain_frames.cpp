// SlidingWindowGraph's chain frames (ChainFrame in sliding_window_graph.h): one pose block per
// chain of a front-end's measurements, its factors, and its marginalisation.
#include "dynamic_fusion_slam/core/fusion/sliding_window_graph.h"

#include "sliding_window_graph_factor.h"

#include <cmath>

namespace dynamic_fusion_slam {
namespace core {

bool SlidingWindowGraph::addChained(const std::string& sensor_id, double ta, const Mat6& anchor_cov,
                                    double tb, const Pose3& Z, const Mat6& cov) {
  const GraphNode* b = find(tb);
  if (!b) return false;
  int id = openFrame(sensor_id, ta);
  std::unique_ptr<Factor> f(new Factor);
  f->type = Factor::Type::Relative;
  f->sensor_id = sensor_id;
  f->tb = b->t;
  f->cost.reset(makeRelativePoseFactor(Z, cov));
  if (!f->cost) return false;
  if (id < 0) {
    const GraphNode* a = find(ta);
    if (!a || !(a->t < b->t)) return false;
    std::unique_ptr<Factor> link(new Factor);
    link->type = Factor::Type::Relative;
    link->sensor_id = sensor_id;
    link->tb = a->t;
    link->cost.reset(makeRelativePoseFactor(Pose3::Identity(), anchor_cov));
    if (!link->cost) return false;
    id = next_frame_id_++;
    ChainFrame& frame = frames_[id];
    frame.sensor_id = sensor_id;
    frame.anchor = a->t;
    NavState s = unpackNode(a->x.data(), a->t);
    s.velocity.setZero();
    s.gyro_bias.setZero();
    s.accel_bias.setZero();
    frame.x = packNode(s);
    std::unique_ptr<Factor> hold(new Factor);
    hold->type = Factor::Type::FrameHold;
    hold->frame = id;
    hold->dim = 9;
    hold->cost.reset(makePoseOnlyHoldFactor());
    link->frame = id;
    // A newer chain of the sensor: its older frames are marginalised at the next slide.
    for (auto& kv : frames_) {
      if (kv.first != id && kv.second.sensor_id == sensor_id) kv.second.open = false;
    }
    factors_.push_back(std::move(hold));
    factors_.push_back(std::move(link));
  }
  f->frame = id;
  factors_.push_back(std::move(f));
  return true;
}

int SlidingWindowGraph::openFrame(const std::string& sensor_id, double ta) const {
  for (const auto& kv : frames_) {
    const ChainFrame& c = kv.second;
    if (c.open && c.sensor_id == sensor_id && std::abs(c.anchor - ta) <= options_.merge_tolerance) {
      return kv.first;
    }
  }
  return -1;
}

bool SlidingWindowGraph::chainFramePose(const std::string& sensor_id, double ta, Pose3* pose) const {
  const int id = openFrame(sensor_id, ta);
  if (id < 0) return false;
  const ChainFrame& c = frames_.at(id);
  *pose = unpackNode(c.x.data(), c.anchor).pose;
  return true;
}

void SlidingWindowGraph::marginaliseFrames(const std::map<std::string, double>& weights) {
  std::vector<int> done;
  for (const auto& kv : frames_) {
    bool used = false;
    for (const auto& f : factors_) {
      used = used || (f->frame == kv.first && f->type == Factor::Type::Relative);
    }
    if (!kv.second.open || !used) done.push_back(kv.first);
  }
  for (int id : done) marginaliseBlock(BlockRef{0.0, id}, weights);
}

}  // namespace core
}  // namespace dynamic_fusion_slam
