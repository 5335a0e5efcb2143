/**
 * @file world.h
 * @brief A simulated world: primitives with materials and textures, moving objects, lights,
 * a ground shadow map, and ray casting through a BVH (world frame, metres, seconds).
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/bvh.h"
#include "dynamic_fusion_slam/core/sim/primitives.h"
#include "dynamic_fusion_slam/core/sim/texture.h"

#include <limits>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

/// Surface properties shared by camera and LiDAR.
struct Material {
  int texture = 0;             ///< index into the world's textures
  double reflectivity = 0.5;   ///< LiDAR reflectivity in [0, 1]
  double specular = 0.0;       ///< camera specular weight (0: matte)
  int shininess_log2 = 4;      ///< Blinn-Phong exponent = 2^shininess_log2
  bool receives_shadow = false;  ///< lit by the sun through the ground shadow map
};

struct PointLight {
  Vec3 position = Vec3::Zero();
  double intensity = 1.0;  ///< relative brightness at distance 0
  double radius = 5.0;     ///< falloff: intensity / (1 + d^2 / radius^2)
};

struct Lighting {
  double ambient = 0.35;
  std::vector<PointLight> lights;
  Vec3 sun_direction = Vec3(0.3, 0.2, 0.93).normalized();  ///< unit, pointing towards the sun
  double sun_intensity = 0.0;
  double sky = -1.0;   ///< albedo-equivalent brightness of rays that hit nothing (<0: black)
};

/// A primitive translating smoothly back and forth between a and b (offsets of its shape),
/// present only for t in [t_from, t_to).
struct MovingObject {
  Primitive shape;
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  double period = 10.0;  ///< [s] for a -> b -> a
  double phase = 0.0;    ///< [rad]
  double t_from = -std::numeric_limits<double>::infinity();
  double t_to = std::numeric_limits<double>::infinity();
  bool active(double t) const { return t >= t_from && t < t_to; }
  Vec3 offset(double t) const;
  Primitive at(double t) const { return shape.translated(offset(t)); }
};

/// Sun-visibility factor on the ground, sampled on a regular x-y grid.
class ShadowMap {
 public:
  bool empty() const { return map_.empty(); }
  /// Factor in [0, 1] (1: fully lit) at (x, y); 1 outside the map.
  float lit(double x, double y) const;
  void set(cv::Mat map, double x0, double y0, double cell) {
    map_ = std::move(map);
    x0_ = x0;
    y0_ = y0;
    cell_ = cell;
  }

 private:
  cv::Mat map_;  ///< CV_32FC1, row = y index
  double x0_ = 0.0, y0_ = 0.0, cell_ = 1.0;
};

class World {
 public:
  World() = default;
  World(const World&) = delete;  // the BVH refers to primitives_
  World& operator=(const World&) = delete;
  World(World&&) = delete;

  int addTexture(Texture t);
  int addMaterial(const Material& m);
  int addPrimitive(const Primitive& p);
  void addMovingObject(const MovingObject& m) { movers_.push_back(m); }
  Lighting& lighting() { return lighting_; }
  const Lighting& lighting() const { return lighting_; }

  /// Build the BVH; call after adding all static primitives (moving objects may come later).
  void finalize();
  /// Compute the sun shadow map over [x0,x1]x[y0,y1] at `cell` metres, ground height from
  /// a downward cast; soft edges by a small blur.
  void computeShadowMap(double x0, double x1, double y0, double y1, double cell);

  /// Nearest hit with t in (t_min, t_max) among static primitives and moving objects at time t.
  bool raycast(const Ray& ray, double t_min, double t_max, double time, Hit& hit) const;
  /// Active moving objects at time `time`, as primitives.
  void movingPrimitivesAt(double time, std::vector<Primitive>& out) const;

  const std::vector<Primitive>& primitives() const { return primitives_; }
  const std::vector<Material>& materials() const { return materials_; }
  const std::vector<Texture>& textures() const { return textures_; }
  const std::vector<MovingObject>& movingObjects() const { return movers_; }
  const Bvh& bvh() const { return bvh_; }
  const ShadowMap& shadowMap() const { return shadow_; }

  /// Free-form description (world type, degenerate axis, ...).
  const std::string& description() const { return description_; }
  void setDescription(std::string d) { description_ = std::move(d); }
  /// World-frame unit axis along which the geometry is invariant (corridor: +x), else zero.
  const Vec3& degenerateAxis() const { return degenerate_axis_; }
  void setDegenerateAxis(const Vec3& a) { degenerate_axis_ = a; }

 private:
  std::string description_;
  Vec3 degenerate_axis_ = Vec3::Zero();
  std::vector<Primitive> primitives_;
  std::vector<Material> materials_;
  std::vector<Texture> textures_;
  std::vector<MovingObject> movers_;
  Lighting lighting_;
  ShadowMap shadow_;
  Bvh bvh_;
  bool finalized_ = false;
};

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
