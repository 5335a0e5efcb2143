#include "dynamic_fusion_slam/core/sim/primitives.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-12;
}  // namespace

Primitive Primitive::quad(const Vec3& p0, const Vec3& e1, const Vec3& e2, int material) {
  Primitive p;
  p.type = PrimitiveType::Quad;
  p.p0 = p0;
  p.e1 = e1;
  p.e2 = e2;
  p.normal = e1.cross(e2).normalized();
  p.len1 = e1.norm();
  p.len2 = e2.norm();
  p.material = material;
  return p;
}

Primitive Primitive::triangle(const Vec3& a, const Vec3& b, const Vec3& c, int material) {
  Primitive p;
  p.type = PrimitiveType::Triangle;
  p.p0 = a;
  p.e1 = b - a;
  p.e2 = c - a;
  p.normal = p.e1.cross(p.e2).normalized();
  p.material = material;
  return p;
}

Primitive Primitive::box(const Vec3& centre, const Vec3& half, double yaw, int material) {
  Primitive p;
  p.type = PrimitiveType::Box;
  p.p0 = centre;
  p.half = half;
  p.R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  p.material = material;
  return p;
}

Primitive Primitive::cylinder(const Vec3& base, double radius, double height, int material) {
  Primitive p;
  p.type = PrimitiveType::Cylinder;
  p.p0 = base;
  p.radius = radius;
  p.height = height;
  p.material = material;
  return p;
}

Primitive Primitive::sphere(const Vec3& centre, double radius, int material) {
  Primitive p;
  p.type = PrimitiveType::Sphere;
  p.p0 = centre;
  p.radius = radius;
  p.material = material;
  return p;
}

Eigen::AlignedBox3d Primitive::bounds() const {
  Eigen::AlignedBox3d b;
  switch (type) {
    case PrimitiveType::Quad:
      b.extend(p0);
      b.extend(p0 + e1);
      b.extend(p0 + e2);
      b.extend(p0 + e1 + e2);
      break;
    case PrimitiveType::Triangle:
      b.extend(p0);
      b.extend(p0 + e1);
      b.extend(p0 + e2);
      break;
    case PrimitiveType::Box: {
      const Vec3 ext = R.cwiseAbs() * half;
      b.extend(p0 - ext);
      b.extend(p0 + ext);
      break;
    }
    case PrimitiveType::Cylinder:
      b.extend(p0 - Vec3(radius, radius, 0.0));
      b.extend(p0 + Vec3(radius, radius, height));
      break;
    case PrimitiveType::Sphere:
      b.extend(p0 - Vec3::Constant(radius));
      b.extend(p0 + Vec3::Constant(radius));
      break;
  }
  // Pad flat boxes so slab tests stay robust.
  b.min().array() -= 1e-6;
  b.max().array() += 1e-6;
  return b;
}

Primitive Primitive::translated(const Vec3& d) const {
  Primitive p = *this;
  p.p0 += d;
  return p;
}

namespace {

bool intersectQuad(const Primitive& p, const Ray& r, double tmin, double tmax, Hit& h) {
  const double denom = p.normal.dot(r.d);
  if (std::abs(denom) < kEps) return false;
  const double t = p.normal.dot(p.p0 - r.o) / denom;
  if (!(t > tmin && t < tmax)) return false;
  const Vec3 q = r.o + t * r.d - p.p0;
  const double s = q.dot(p.e1) / p.len1, w = q.dot(p.e2) / p.len2;  // [m] along the edges
  if (s < 0.0 || s > p.len1 || w < 0.0 || w > p.len2) return false;
  h.t = t;
  h.normal = p.normal;
  h.u = s;
  h.v = w;
  h.material = p.material;
  return true;
}

bool intersectTriangle(const Primitive& p, const Ray& r, double tmin, double tmax, Hit& h) {
  const Vec3 pv = r.d.cross(p.e2);
  const double det = p.e1.dot(pv);
  if (std::abs(det) < kEps) return false;
  const double inv = 1.0 / det;
  const Vec3 tv = r.o - p.p0;
  const double a = tv.dot(pv) * inv;
  if (a < 0.0 || a > 1.0) return false;
  const Vec3 qv = tv.cross(p.e1);
  const double b = r.d.dot(qv) * inv;
  if (b < 0.0 || a + b > 1.0) return false;
  const double t = p.e2.dot(qv) * inv;
  if (!(t > tmin && t < tmax)) return false;
  h.t = t;
  h.normal = p.normal;
  // World-anchored planar coordinates so neighbouring triangles share a continuous texture.
  const Vec3 q = r.o + t * r.d;
  h.u = q.x();
  h.v = q.y() + 0.37 * q.z();
  h.material = p.material;
  return true;
}

bool intersectBox(const Primitive& p, const Ray& r, double tmin, double tmax, Hit& h) {
  const Vec3 o = p.R.transpose() * (r.o - p.p0);
  const Vec3 d = p.R.transpose() * r.d;
  double tn = -kInf, tf = kInf;
  int axis_n = 0, axis_f = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < kEps) {
      if (o[a] < -p.half[a] || o[a] > p.half[a]) return false;
      continue;
    }
    double t1 = (-p.half[a] - o[a]) / d[a];
    double t2 = (p.half[a] - o[a]) / d[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > tn) { tn = t1; axis_n = a; }
    if (t2 < tf) { tf = t2; axis_f = a; }
  }
  if (tn > tf) return false;
  double t;
  int axis;
  if (tn > tmin && tn < tmax) {
    t = tn;
    axis = axis_n;
  } else if (tf > tmin && tf < tmax) {
    t = tf;
    axis = axis_f;
  } else {
    return false;
  }
  const Vec3 q = o + t * d;
  Vec3 n_local = Vec3::Zero();
  n_local[axis] = q[axis] > 0.0 ? 1.0 : -1.0;
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  h.t = t;
  h.normal = p.R * n_local;
  h.u = q[a1] + p.half[a1] + 0.5 * axis;
  h.v = q[a2] + p.half[a2];
  h.material = p.material;
  return true;
}

bool intersectCylinder(const Primitive& p, const Ray& r, double tmin, double tmax, Hit& h) {
  const Vec3 o = r.o - p.p0;
  bool found = false;
  double best = tmax;
  // Side.
  const double a = r.d.x() * r.d.x() + r.d.y() * r.d.y();
  if (a > kEps) {
    const double b = 2.0 * (r.d.x() * o.x() + r.d.y() * o.y());
    const double c = o.x() * o.x() + o.y() * o.y() - p.radius * p.radius;
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      const double roots[2] = {(-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)};
      for (double t : roots) {
        if (!(t > tmin && t < best)) continue;
        const double z = o.z() + t * r.d.z();
        if (z < 0.0 || z > p.height) continue;
        const double x = o.x() + t * r.d.x(), y = o.y() + t * r.d.y();
        best = t;
        found = true;
        h.normal = Vec3(x, y, 0.0) / p.radius;
        h.u = std::atan2(y, x) * p.radius;
        h.v = z;
        break;
      }
    }
  }
  // Caps.
  if (std::abs(r.d.z()) > kEps) {
    for (double zc : {0.0, p.height}) {
      const double t = (zc - o.z()) / r.d.z();
      if (!(t > tmin && t < best)) continue;
      const double x = o.x() + t * r.d.x(), y = o.y() + t * r.d.y();
      if (x * x + y * y > p.radius * p.radius) continue;
      best = t;
      found = true;
      h.normal = Vec3(0.0, 0.0, zc > 0.0 ? 1.0 : -1.0);
      h.u = x;
      h.v = y;
    }
  }
  if (found) {
    h.t = best;
    h.material = p.material;
  }
  return found;
}

bool intersectSphere(const Primitive& p, const Ray& r, double tmin, double tmax, Hit& h) {
  const Vec3 o = r.o - p.p0;
  const double b = o.dot(r.d);
  const double c = o.squaredNorm() - p.radius * p.radius;
  const double disc = b * b - c;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  double t = -b - sq;
  if (!(t > tmin && t < tmax)) {
    t = -b + sq;
    if (!(t > tmin && t < tmax)) return false;
  }
  const Vec3 q = o + t * r.d;
  h.t = t;
  h.normal = q / p.radius;
  h.u = std::atan2(q.y(), q.x()) * p.radius;
  h.v = std::asin(std::max(-1.0, std::min(1.0, q.z() / p.radius))) * p.radius;
  h.material = p.material;
  return true;
}

}  // namespace

bool intersect(const Primitive& p, const Ray& ray, double t_min, double t_max, Hit& hit) {
  switch (p.type) {
    case PrimitiveType::Quad: return intersectQuad(p, ray, t_min, t_max, hit);
    case PrimitiveType::Triangle: return intersectTriangle(p, ray, t_min, t_max, hit);
    case PrimitiveType::Box: return intersectBox(p, ray, t_min, t_max, hit);
    case PrimitiveType::Cylinder: return intersectCylinder(p, ray, t_min, t_max, hit);
    case PrimitiveType::Sphere: return intersectSphere(p, ray, t_min, t_max, hit);
  }
  return false;
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
