/**
 * @file bvh.h
 * @brief Bounding-volume hierarchy over a primitive list: nearest-hit ray casting for the
 * LiDAR and frustum queries for the tiled camera renderer.
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/primitives.h"

#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

/// A half-space n.x + d >= 0 (inside).
struct Plane {
  Vec3 n = Vec3::UnitZ();
  double d = 0.0;
};

class Bvh {
 public:
  /// Build over prims (kept by reference: prims must outlive this object and not change).
  void build(const std::vector<Primitive>* prims);
  /// Nearest hit with t in (t_min, t_max); hit.primitive is set to the primitive index.
  bool raycast(const Ray& ray, double t_min, double t_max, Hit& hit) const;
  /// Indices of primitives whose bounds are not entirely outside one of the planes.
  void queryFrustum(const std::vector<Plane>& planes, std::vector<int>& out) const;
  std::size_t nodeCount() const { return nodes_.size(); }

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int first = 0;   ///< leaf: first index in order_; inner: left child (right = first + 1)
    int count = 0;   ///< > 0: leaf
  };
  void buildNode(int self, int begin, int end);

  const std::vector<Primitive>* prims_ = nullptr;
  std::vector<Eigen::AlignedBox3d> bounds_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
