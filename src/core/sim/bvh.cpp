#include "dynamic_fusion_slam/core/sim/bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

namespace {
constexpr int kLeafSize = 2;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool boxOutsidePlane(const Eigen::AlignedBox3d& b, const Plane& p) {
  // The box corner furthest along n; if even it is outside, the whole box is.
  const Vec3 c(p.n.x() >= 0 ? b.max().x() : b.min().x(), p.n.y() >= 0 ? b.max().y() : b.min().y(),
               p.n.z() >= 0 ? b.max().z() : b.min().z());
  return p.n.dot(c) + p.d < 0.0;
}

}  // namespace

void Bvh::build(const std::vector<Primitive>* prims) {
  prims_ = prims;
  nodes_.clear();
  order_.clear();
  bounds_.clear();
  if (prims_ == nullptr || prims_->empty()) return;
  bounds_.reserve(prims_->size());
  for (const Primitive& p : *prims_) bounds_.push_back(p.bounds());
  order_.resize(prims_->size());
  for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
  nodes_.reserve(2 * prims_->size());
  nodes_.emplace_back();
  buildNode(0, 0, static_cast<int>(order_.size()));
}

void Bvh::buildNode(int self, int begin, int end) {
  Eigen::AlignedBox3d box, centroids;
  for (int i = begin; i < end; ++i) {
    box.extend(bounds_[order_[i]]);
    centroids.extend(bounds_[order_[i]].center());
  }
  nodes_[self].box = box;
  if (end - begin <= kLeafSize) {
    nodes_[self].first = begin;
    nodes_[self].count = end - begin;
    return;
  }
  int axis = 0;
  centroids.sizes().maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return bounds_[a].center()[axis] < bounds_[b].center()[axis]; });
  const int left = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[self].first = left;
  nodes_[self].count = 0;
  buildNode(left, begin, mid);
  buildNode(left + 1, mid, end);
}

bool Bvh::raycast(const Ray& ray, double t_min, double t_max, Hit& hit) const {
  if (nodes_.empty()) return false;
  const Vec3 inv(std::abs(ray.d.x()) > 1e-30 ? 1.0 / ray.d.x() : 1e30,
                 std::abs(ray.d.y()) > 1e-30 ? 1.0 / ray.d.y() : 1e30,
                 std::abs(ray.d.z()) > 1e-30 ? 1.0 / ray.d.z() : 1e30);
  // Each stack entry keeps its box's entry distance (which does not depend on t_max): when
  // popped, the box is skipped if the nearest hit found since is closer than that entry.
  int stack[64];
  double entry[64];
  int sp = 0;
  const double t_root = rayBoxEntry(nodes_[0].box, ray.o, inv, t_max);
  if (t_root == kInf) return false;
  stack[sp] = 0;
  entry[sp++] = t_root;
  bool found = false;
  double best = t_max;
  Hit tmp;
  while (sp > 0) {
    --sp;
    if (entry[sp] > best) continue;
    const Node& n = nodes_[stack[sp]];
    if (n.count > 0) {
      for (int k = 0; k < n.count; ++k) {
        const int idx = order_[n.first + k];
        if (intersect((*prims_)[idx], ray, t_min, best, tmp)) {
          best = tmp.t;
          hit = tmp;
          hit.primitive = idx;
          found = true;
        }
      }
    } else {
      const int l = n.first, r = n.first + 1;
      const double tl = rayBoxEntry(nodes_[l].box, ray.o, inv, best);
      const double tr = rayBoxEntry(nodes_[r].box, ray.o, inv, best);
      if (sp + 2 > 64) continue;  // cannot happen for balanced trees; stay safe
      if (tl < tr) {
        if (tr != kInf) { stack[sp] = r; entry[sp++] = tr; }
        if (tl != kInf) { stack[sp] = l; entry[sp++] = tl; }
      } else {
        if (tl != kInf) { stack[sp] = l; entry[sp++] = tl; }
        if (tr != kInf) { stack[sp] = r; entry[sp++] = tr; }
      }
    }
  }
  return found;
}

void Bvh::queryFrustum(const std::vector<Plane>& planes, std::vector<int>& out) const {
  out.clear();
  if (nodes_.empty()) return;
  int stack[64];
  int sp = 0;
  stack[sp++] = 0;
  while (sp > 0) {
    const Node& n = nodes_[stack[--sp]];
    bool outside = false;
    for (const Plane& p : planes)
      if (boxOutsidePlane(n.box, p)) {
        outside = true;
        break;
      }
    if (outside) continue;
    if (n.count > 0) {
      for (int k = 0; k < n.count; ++k) {
        const int idx = order_[n.first + k];
        bool prim_out = false;
        for (const Plane& p : planes)
          if (boxOutsidePlane(bounds_[idx], p)) {
            prim_out = true;
            break;
          }
        if (!prim_out) out.push_back(idx);
      }
    } else if (sp + 2 <= 64) {
      stack[sp++] = n.first;
      stack[sp++] = n.first + 1;
    }
  }
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
