#include "dynamic_fusion_slam/core/sim/world.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

Vec3 MovingObject::offset(double t) const {
  const double s = 0.5 - 0.5 * std::cos(2.0 * M_PI * t / period + phase);
  return a + (b - a) * s;
}

float ShadowMap::lit(double x, double y) const {
  if (map_.empty()) return 1.f;
  const double fx = (x - x0_) / cell_, fy = (y - y0_) / cell_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < map_.cols - 1 && fy < map_.rows - 1)) return 1.f;
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  const float tx = static_cast<float>(fx - ix), ty = static_cast<float>(fy - iy);
  const float* r0 = map_.ptr<float>(iy);
  const float* r1 = map_.ptr<float>(iy + 1);
  const float a = r0[ix] + (r0[ix + 1] - r0[ix]) * tx;
  const float b = r1[ix] + (r1[ix + 1] - r1[ix]) * tx;
  return a + (b - a) * ty;
}

int World::addTexture(Texture t) {
  textures_.push_back(std::move(t));
  return static_cast<int>(textures_.size()) - 1;
}

int World::addMaterial(const Material& m) {
  materials_.push_back(m);
  return static_cast<int>(materials_.size()) - 1;
}

int World::addPrimitive(const Primitive& p) {
  if (finalized_) throw std::logic_error("World::addPrimitive after finalize()");
  primitives_.push_back(p);
  return static_cast<int>(primitives_.size()) - 1;
}

void World::finalize() {
  for (const Primitive& p : primitives_)
    if (p.material < 0 || p.material >= static_cast<int>(materials_.size()))
      throw std::logic_error("World::finalize: primitive with unknown material");
  for (const Material& m : materials_)
    if (m.texture < 0 || m.texture >= static_cast<int>(textures_.size()))
      throw std::logic_error("World::finalize: material with unknown texture");
  bvh_.build(&primitives_);
  finalized_ = true;
}

void World::computeShadowMap(double x0, double x1, double y0, double y1, double cell) {
  if (!finalized_ || lighting_.sun_intensity <= 0.0 || !(cell > 0.0)) return;
  const int nx = static_cast<int>(std::ceil((x1 - x0) / cell)) + 1;
  const int ny = static_cast<int>(std::ceil((y1 - y0) / cell)) + 1;
  cv::Mat map(ny, nx, CV_32FC1, cv::Scalar(1.f));
  const Vec3 sun = lighting_.sun_direction.normalized();
  for (int r = 0; r < ny; ++r) {
    for (int c = 0; c < nx; ++c) {
      const double x = x0 + c * cell, y = y0 + r * cell;
      Ray down;
      down.o = Vec3(x, y, 200.0);
      down.d = Vec3(0, 0, -1);
      Hit g;
      if (!bvh_.raycast(down, 0.0, 400.0, g)) continue;
      if (!materials_[g.primitive >= 0 ? primitives_[g.primitive].material : 0].receives_shadow) continue;
      Ray up;
      up.o = down.o + g.t * down.d + 0.02 * g.normal;
      up.d = sun;
      Hit s;
      if (bvh_.raycast(up, 0.0, 200.0, s)) map.at<float>(r, c) = 0.f;
    }
  }
  cv::GaussianBlur(map, map, cv::Size(5, 5), 1.2);
  shadow_.set(map, x0, y0, cell);
}

bool World::raycast(const Ray& ray, double t_min, double t_max, double time, Hit& hit) const {
  bool found = bvh_.raycast(ray, t_min, t_max, hit);
  double best = found ? hit.t : t_max;
  Hit tmp;
  for (const MovingObject& m : movers_) {
    if (!m.active(time)) continue;
    if (intersect(m.at(time), ray, t_min, best, tmp)) {
      best = tmp.t;
      hit = tmp;
      hit.primitive = -1;
      found = true;
    }
  }
  return found;
}

void World::movingPrimitivesAt(double time, std::vector<Primitive>& out) const {
  out.clear();
  for (const MovingObject& m : movers_)
    if (m.active(time)) out.push_back(m.at(time));
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
