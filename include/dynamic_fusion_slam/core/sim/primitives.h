/**
 * @file primitives.h
 * @brief Geometric primitives of the simulated worlds and their exact ray intersection.
 *
 * All quantities in the world frame, metres. Rays have unit directions, so the hit
 * parameter t is the Euclidean distance from the ray origin.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <algorithm>
#include <cstdint>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

enum class PrimitiveType : std::uint8_t { Quad, Triangle, Box, Cylinder, Sphere };

/// A ray with origin o and unit direction d.
struct Ray {
  Vec3 o = Vec3::Zero();
  Vec3 d = Vec3::UnitX();
};

/// The nearest intersection found.
struct Hit {
  double t = 0.0;                 ///< distance along the ray [m]
  Vec3 normal = Vec3::UnitZ();    ///< outward geometric unit normal (world)
  double u = 0.0, v = 0.0;        ///< surface coordinates [m] for texturing
  int material = -1;
  int primitive = -1;             ///< index in the world's primitive list (-1 for moving objects)
};

/// One primitive. Use the factory functions; fields depend on the type.
struct Primitive {
  PrimitiveType type = PrimitiveType::Quad;
  int material = 0;
  Vec3 p0 = Vec3::Zero();      ///< quad/triangle corner; box/sphere centre; cylinder base centre
  Vec3 e1 = Vec3::UnitX();     ///< quad/triangle first edge (quads: rectangles, e1 ⟂ e2)
  Vec3 e2 = Vec3::UnitY();     ///< quad/triangle second edge
  Vec3 normal = Vec3::UnitZ(); ///< quad/triangle unit normal, along e1 x e2
  Mat3 R = Mat3::Identity();   ///< box: rotation world_from_box
  Vec3 half = Vec3::Ones();    ///< box half extents [m]
  double radius = 1.0;         ///< cylinder / sphere radius [m]
  double height = 1.0;         ///< vertical cylinder height [m]
  double len1 = 1.0, len2 = 1.0;  ///< quad: |e1|, |e2| (precomputed)

  /// Rectangle p0 + s*e1 + r*e2, s, r in [0,1]; e1 must be perpendicular to e2.
  static Primitive quad(const Vec3& p0, const Vec3& e1, const Vec3& e2, int material);
  static Primitive triangle(const Vec3& a, const Vec3& b, const Vec3& c, int material);
  /// Box with centre, half extents and yaw about world z [rad].
  static Primitive box(const Vec3& centre, const Vec3& half, double yaw, int material);
  /// Vertical cylinder standing on base centre (axis +z), with both caps.
  static Primitive cylinder(const Vec3& base, double radius, double height, int material);
  static Primitive sphere(const Vec3& centre, double radius, int material);

  Eigen::AlignedBox3d bounds() const;
  /// The same primitive moved by d.
  Primitive translated(const Vec3& d) const;
};

/// Exact intersection with t in (t_min, t_max); fills hit (not hit.primitive) when found.
bool intersect(const Primitive& p, const Ray& ray, double t_min, double t_max, Hit& hit);

/// Slab test of a ray (given 1/d per axis) against a box; returns entry distance or +inf.
/// Inline: the BVH traversal calls it for every node it visits.
inline double rayBoxEntry(const Eigen::AlignedBox3d& box, const Vec3& o, const Vec3& inv_d,
                          double t_max) {
  double t0 = 0.0, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    double ta = (box.min()[a] - o[a]) * inv_d[a];
    double tb = (box.max()[a] - o[a]) * inv_d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = ta > t0 ? ta : t0;
    t1 = tb < t1 ? tb : t1;
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
