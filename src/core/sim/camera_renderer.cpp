#include "dynamic_fusion_slam/core/sim/camera_renderer.h"

#include "camera_shading.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

using shading::addLights4;
using shading::specular;

namespace {
constexpr int kTile = 16;
constexpr int kMaxLights = 4;  ///< = the four lanes of addLights4
constexpr std::size_t kNoiseSize = 1u << 20;
}  // namespace

/// A candidate primitive (or box face) with its camera-centre-dependent terms (per frame).
struct CameraRenderer::Candidate {
  double min_dist = 0.0;  ///< distance from the camera centre to the primitive's bounds
  int kind = 0;           ///< 0 generic, 1 quad, 2 triangle
  int prim = 0;           ///< >= 0 static index, < 0: -1 - mover index
  int material = 0;
  int surface = -1;       ///< planar face id in this frame (kinds 1, 2); -1 for generic
  Vec3 a = Vec3::Zero(), b = Vec3::Zero(), c = Vec3::Zero();  ///< quad: n, e1/|e1|, e2/|e2|; triangle: e2 x e1, e2 x tv, tv x e1
  double k0 = 0, k1 = 0, k2 = 0, k3 = 0, k4 = 0;
  double u_offset = 0.0;  ///< added to a quad's texture u (box faces: 0.5 * axis, as intersect())
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  ///< planar kinds: unit normal (world)
  bool operator<(const Candidate& o) const { return min_dist < o.min_dist; }
};

/// What one pixel's ray hit (world frame).
struct CameraRenderer::PixelHit {
  bool found = false;
  double t = 0.0;                                   ///< range [m]
  double u = 0.0, v = 0.0;                          ///< texture coordinates [m]
  Eigen::Vector3f d = Eigen::Vector3f::UnitZ();     ///< unit ray direction
  Eigen::Vector3f n = Eigen::Vector3f::UnitZ();     ///< geometric unit normal (either side)
  int material = 0;
  int surface = -1;  ///< planar face id, -1 for curved surfaces or no hit
};

/// Everything one frame needs, shared read-only by the threads.
struct CameraRenderer::FrameContext {
  const World* world = nullptr;
  Mat3 R;                    ///< world_from_camera
  Eigen::Matrix3f Rf;        ///< R, float
  Vec3 o;                    ///< camera centre in world
  double t = 0.0;
  double exposure = 1.0;
  double max_distance = 200.0;
  float inv_fx = 1.f / 400.f;
  std::vector<Primitive> movers;
  std::vector<Eigen::AlignedBox3d> mover_bounds;
  /// Candidates of every static primitive (those of primitive i at [first[i], first[i+1]))
  /// and of every active mover, computed once per frame.
  std::vector<Candidate> table, mover_table;
  std::vector<int> first, mover_first;
  /// Materials in the form the shading loop reads (float, texture resolved).
  struct Shade {
    const Texture* texture = nullptr;
    float specular = 0.f;
    int shininess_log2 = 4;
    bool receives_shadow = false;
  };
  /// The (up to kMaxLights = 4) strongest lights as a structure of arrays; unused slots have
  /// zero intensity and a far position.
  float light_x[kMaxLights] = {1e6f, 1e6f, 1e6f, 1e6f}, light_y[kMaxLights] = {1e6f, 1e6f, 1e6f, 1e6f},
        light_z[kMaxLights] = {1e6f, 1e6f, 1e6f, 1e6f};
  float light_i[kMaxLights] = {0.f, 0.f, 0.f, 0.f}, light_inv_r2[kMaxLights] = {0.f, 0.f, 0.f, 0.f};
  std::vector<Shade> shades;
  Eigen::Vector3f o_f = Eigen::Vector3f::Zero();  ///< camera centre, float
  Eigen::Vector3f sun = Eigen::Vector3f::UnitZ();
  float sun_intensity = 0.f, ambient = 0.f, sky = -1.f;
  float grey_scale = 255.f;  ///< exposure * 255
  cv::Mat* image = nullptr;
  cv::Mat* depth = nullptr;
  std::size_t noise_offset = 0;

  /// Light at point p with unit normal n facing the viewer, seen along unit ray d, on
  /// material m: diffuse = base->x + sun->x * lit, specular = base->y + sun->y * lit, with
  /// base the ambient and point lights, sun the unshadowed sun terms and lit the shadow
  /// factor of the point (1 where the material receives no shadow).
  void light(const Shade& m, const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Eigen::Vector3f& d,
             Eigen::Vector2f* base, Eigen::Vector2f* sun_terms) const {
    float light = ambient, spec = 0.f;
    const bool shiny = m.specular > 0.f;
    addLights4(light_x, light_y, light_z, light_i, light_inv_r2, p, n, d, shiny ? m.shininess_log2 : 0, &light,
               &spec);
    *base = Eigen::Vector2f(light, spec * m.specular);
    *sun_terms = Eigen::Vector2f::Zero();
    if (sun_intensity > 0.f) {
      const float ndl = n.dot(sun);
      if (ndl > 0.f)
        *sun_terms = Eigen::Vector2f(sun_intensity * ndl, shiny ? m.specular * sun_intensity *
                                                                      specular(n, sun - d, m.shininess_log2)
                                                                : 0.f);
    }
  }
  /// Shadow factor at p for material m.
  float lit(const Shade& m, const Eigen::Vector3f& p) const {
    return m.receives_shadow && sun_intensity > 0.f ? world->shadowMap().lit(p.x(), p.y()) : 1.f;
  }
};

CameraRenderer::CameraRenderer(const CameraIntrinsics& intr, double pixel_noise, int threads, std::uint64_t seed,
                               bool block_shading)
    : intrinsics_(intr), threads_(std::max(1, threads)), block_shading_(block_shading), rng_(seed) {
  dirs_.resize(static_cast<std::size_t>(intr.width) * intr.height);
  for (int v = 0; v < intr.height; ++v)
    for (int u = 0; u < intr.width; ++u)
      dirs_[static_cast<std::size_t>(v) * intr.width + u] =
          Eigen::Vector3f(static_cast<float>((u - intr.cx) / intr.fx), static_cast<float>((v - intr.cy) / intr.fy), 1.f)
              .normalized();
  noise_.resize(kNoiseSize);
  std::normal_distribution<float> N(0.f, static_cast<float>(pixel_noise));
  for (float& n : noise_) n = N(rng_);
}

void CameraRenderer::appendCandidates(const Primitive& p, int id, const Vec3& o, int surface_base,
                                      std::vector<Candidate>& out) {
  auto planar = [&](const Primitive& q, double u_offset) {
    Candidate k;
    k.min_dist = q.bounds().exteriorDistance(o);
    k.prim = id;
    k.material = q.material;
    k.surface = surface_base + static_cast<int>(out.size());
    k.normal = q.normal.cast<float>();
    k.u_offset = u_offset;
    if (q.type == PrimitiveType::Quad) {
      k.kind = 1;
      k.a = q.normal;
      k.b = q.e1 / q.len1;
      k.c = q.e2 / q.len2;
      k.k0 = q.normal.dot(q.p0 - o);
      k.k1 = (o - q.p0).dot(k.b);
      k.k2 = (o - q.p0).dot(k.c);
      k.k3 = q.len1;
      k.k4 = q.len2;
    } else {
      const Vec3 tv = o - q.p0;
      k.kind = 2;
      k.a = q.e2.cross(q.e1);
      k.b = q.e2.cross(tv);
      k.c = tv.cross(q.e1);
      k.k0 = q.e2.dot(k.c);
    }
    out.push_back(k);
  };
  switch (p.type) {
    case PrimitiveType::Quad:
    case PrimitiveType::Triangle:
      planar(p, 0.0);
      return;
    case PrimitiveType::Box: {
      // Face (axis a, side s) as the quad p0 + x e1 + y e2 with e1 along local axis a+1 and
      // e2 along a+2 from the corner (-half): its (x, y) are intersect()'s box (u - 0.5 a, v).
      // From outside, the nearest hit is on a face whose outer side holds o.
      const Vec3 ol = p.R.transpose() * (o - p.p0);
      const bool inside = (ol.cwiseAbs() - p.half).maxCoeff() <= 0.0;
      for (int a = 0; a < 3; ++a)
        for (int side = -1; side <= 1; side += 2) {
          if (!inside && !(side * ol[a] > p.half[a])) continue;
          const int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
          Vec3 corner = Vec3::Zero();
          corner[a] = side * p.half[a];
          corner[a1] = -p.half[a1];
          corner[a2] = -p.half[a2];
          planar(Primitive::quad(p.p0 + p.R * corner, p.R.col(a1) * (2.0 * p.half[a1]),
                                 p.R.col(a2) * (2.0 * p.half[a2]), p.material),
                 0.5 * a);
        }
      return;
    }
    default: {
      Candidate k;
      k.min_dist = p.bounds().exteriorDistance(o);
      k.prim = id;
      k.material = p.material;
      out.push_back(k);
      return;
    }
  }
}

void CameraRenderer::render(const World& world, const Pose3& T_world_camera, double t, double exposure,
                            cv::Mat& image, cv::Mat* depth, double max_distance) {
  const int W = intrinsics_.width, H = intrinsics_.height;
  image.create(H, W, CV_8UC1);
  if (depth != nullptr) depth->create(H, W, CV_32FC1);
  if (!T_world_camera.matrix().allFinite() || !std::isfinite(exposure)) {
    image.setTo(cv::Scalar(0));
    if (depth != nullptr) depth->setTo(cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
    return;
  }
  FrameContext ctx;
  ctx.world = &world;
  ctx.R = T_world_camera.linear();
  ctx.Rf = ctx.R.cast<float>();
  ctx.o = T_world_camera.translation();
  ctx.t = t;
  ctx.exposure = exposure;
  ctx.max_distance = max_distance;
  ctx.inv_fx = static_cast<float>(1.0 / intrinsics_.fx);
  world.movingPrimitivesAt(t, ctx.movers);
  for (const Primitive& p : ctx.movers) ctx.mover_bounds.push_back(p.bounds());
  // Per-frame candidate terms of every primitive (the camera centre is fixed in a frame).
  const auto& prims = world.primitives();
  ctx.table.reserve(prims.size() + 8);
  ctx.first.reserve(prims.size() + 1);
  for (std::size_t i = 0; i < prims.size(); ++i) {
    ctx.first.push_back(static_cast<int>(ctx.table.size()));
    appendCandidates(prims[i], static_cast<int>(i), ctx.o, 0, ctx.table);
  }
  ctx.first.push_back(static_cast<int>(ctx.table.size()));
  const int mover_base = static_cast<int>(ctx.table.size());
  for (std::size_t k = 0; k < ctx.movers.size(); ++k) {
    ctx.mover_first.push_back(static_cast<int>(ctx.mover_table.size()));
    appendCandidates(ctx.movers[k], -1 - static_cast<int>(k), ctx.o, mover_base, ctx.mover_table);
  }
  ctx.mover_first.push_back(static_cast<int>(ctx.mover_table.size()));
  ctx.image = &image;
  ctx.depth = depth;
  ctx.noise_offset = std::uniform_int_distribution<std::size_t>(0, kNoiseSize - 1)(rng_);
  // The strongest lights at the camera position.
  std::vector<std::pair<double, int>> ranked;
  const auto& lights = world.lighting().lights;
  for (std::size_t k = 0; k < lights.size(); ++k) {
    const double d2 = (lights[k].position - ctx.o).squaredNorm();
    ranked.emplace_back(-lights[k].intensity / (1.0 + d2 / (lights[k].radius * lights[k].radius)), static_cast<int>(k));
  }
  std::sort(ranked.begin(), ranked.end());
  for (std::size_t k = 0; k < ranked.size() && k < static_cast<std::size_t>(kMaxLights); ++k) {
    const PointLight& L = lights[ranked[k].second];
    ctx.light_x[k] = static_cast<float>(L.position.x());
    ctx.light_y[k] = static_cast<float>(L.position.y());
    ctx.light_z[k] = static_cast<float>(L.position.z());
    ctx.light_i[k] = static_cast<float>(L.intensity);
    ctx.light_inv_r2[k] = static_cast<float>(1.0 / (L.radius * L.radius));
  }
  for (const Material& m : world.materials()) {
    FrameContext::Shade sh;
    sh.texture = &world.textures()[m.texture];
    sh.specular = static_cast<float>(m.specular);
    sh.shininess_log2 = m.shininess_log2;
    sh.receives_shadow = m.receives_shadow;
    ctx.shades.push_back(sh);
  }
  const Lighting& lighting = world.lighting();
  ctx.o_f = ctx.o.cast<float>();
  ctx.sun = lighting.sun_direction.cast<float>();
  ctx.sun_intensity = static_cast<float>(lighting.sun_intensity);
  ctx.ambient = static_cast<float>(lighting.ambient);
  ctx.sky = static_cast<float>(lighting.sky);
  ctx.grey_scale = static_cast<float>(exposure * 255.0);

  // Tile rows are handed out one at a time to whichever thread is free (a thread that is
  // descheduled or has the expensive rows does not hold the others up). Each row writes its
  // own pixels only and its noise is indexed by pixel, so the image does not depend on
  // which thread renders which row.
  const int tile_rows = (H + kTile - 1) / kTile;
  std::atomic<int> next_row{0};
  auto work = [&]() {
    std::vector<int> scratch;
    std::vector<Candidate> order;
    std::vector<PixelHit> hits(static_cast<std::size_t>(kTile) * kTile);
    for (int r = next_row++; r < tile_rows; r = next_row++) renderTileRow(ctx, r, scratch, order, hits);
  };
  if (threads_ == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (int k = 1; k < threads_; ++k) pool.emplace_back(work);
    work();
    for (std::thread& th : pool) th.join();
  }
}

bool CameraRenderer::coversTile(const FrameContext& ctx, const std::vector<Candidate>& order, int ua, int ub,
                                int va, int vb) const {
  // The first candidate, a quad, hit by the four corner rays of the tile well inside its
  // edges: the hit points of all the tile's rays lie in the convex hull of the corner hits,
  // hence on the quad, and the largest of their distances is at a corner (|x - o| is convex).
  // If every other candidate's bounds are further than that, none can be nearer anywhere.
  if (order.empty() || order[0].kind != 1) return false;
  const Candidate& k = order[0];
  const int W = intrinsics_.width;
  constexpr double kMargin = 1e-6;  // [m]: float rounding of the in-between rays stays inside
  double t_max = 0.0;
  const int us[2] = {ua, ub}, vs[2] = {va, vb};
  for (int cu = 0; cu < 2; ++cu)
    for (int cv = 0; cv < 2; ++cv) {
      const Vec3 d = (ctx.Rf * dirs_[static_cast<std::size_t>(vs[cv]) * W + us[cu]]).cast<double>();
      const double dn = k.a.dot(d);
      if (std::abs(dn) < 1e-12) return false;
      const double t = k.k0 / dn;
      if (!(t > 1e-3 && t < ctx.max_distance)) return false;
      const double sq = k.k1 + t * k.b.dot(d), wq = k.k2 + t * k.c.dot(d);
      if (!(sq > kMargin && sq < k.k3 - kMargin && wq > kMargin && wq < k.k4 - kMargin)) return false;
      t_max = std::max(t_max, t);
    }
  return order.size() < 2 || order[1].min_dist > t_max * (1.0 + 1e-9) + 1e-6;
}

void CameraRenderer::castPixel(const FrameContext& ctx, const std::vector<Candidate>& order, int u, int v,
                               PixelHit& out) const {
  const auto& prims = ctx.world->primitives();
  const Eigen::Vector3f df = ctx.Rf * dirs_[static_cast<std::size_t>(v) * intrinsics_.width + u];
  Ray ray;
  ray.o = ctx.o;
  ray.d = df.cast<double>();
  const Vec3& d = ray.d;
  double best = ctx.max_distance;
  const Candidate* win = nullptr;
  double win_s = 0.0, win_w = 0.0;
  Hit tmp, generic;
  for (const Candidate& k : order) {
    if (k.min_dist >= best) break;
    if (k.kind == 1) {
      const double dn = k.a.dot(d);
      if (std::abs(dn) < 1e-12) continue;
      const double t = k.k0 / dn;
      if (!(t > 1e-4 && t < best)) continue;
      const double sq = k.k1 + t * k.b.dot(d);
      if (sq < 0.0 || sq > k.k3) continue;
      const double wq = k.k2 + t * k.c.dot(d);
      if (wq < 0.0 || wq > k.k4) continue;
      best = t;
      win = &k;
      win_s = sq;
      win_w = wq;
    } else if (k.kind == 2) {
      const double det = k.a.dot(d);
      if (std::abs(det) < 1e-12) continue;
      // Reject without the division first: ta = na / det in [0, 1], tb = nb / det >= 0 and
      // ta + tb <= 1, with a relative slack so that the exact tests below decide the edges.
      const double na = k.b.dot(d), nb = k.c.dot(d), slack = 1e-9 * std::abs(det);
      if (det > 0.0 ? (na < -slack || nb < -slack || na + nb > det + slack)
                    : (na > slack || nb > slack || na + nb < det - slack))
        continue;
      // ... and t = k0 / det in (0, best).
      if (!(k.k0 * det > 0.0) || std::abs(k.k0) > best * std::abs(det) * (1.0 + 1e-9)) continue;
      const double inv = 1.0 / det;
      const double ta = na * inv;
      if (ta < 0.0 || ta > 1.0) continue;
      const double tb = nb * inv;
      if (tb < 0.0 || ta + tb > 1.0) continue;
      const double t = k.k0 * inv;
      if (!(t > 1e-4 && t < best)) continue;
      best = t;
      win = &k;
    } else {
      const Primitive& p = k.prim >= 0 ? prims[k.prim] : ctx.movers[-1 - k.prim];
      if (intersect(p, ray, 1e-4, best, tmp)) {
        best = tmp.t;
        generic = tmp;
        win = &k;
      }
    }
  }
  out.d = df;
  out.found = win != nullptr;
  out.surface = -1;
  if (!out.found) return;
  out.t = best;
  if (win->kind == 0) {
    out.n = generic.normal.cast<float>();
    out.u = generic.u;
    out.v = generic.v;
    out.material = generic.material;
    return;
  }
  out.n = win->normal;
  out.material = win->material;
  out.surface = win->surface;
  if (win->kind == 1) {
    out.u = win_s + win->u_offset;
    out.v = win_w;
  } else {
    const Vec3 q = ray.o + best * d;
    out.u = q.x();
    out.v = q.y() + 0.37 * q.z();
  }
}

float CameraRenderer::shadePixel(const FrameContext& ctx, const PixelHit& h) const {
  if (!h.found)
    return ctx.sky < 0.f ? 0.f : ctx.sky * (0.85f + 0.15f * std::max(0.f, h.d.z()));
  const FrameContext::Shade& m = ctx.shades[h.material];
  Eigen::Vector3f n = h.n;
  float ndv = n.dot(h.d);
  if (ndv > 0.f) {
    n = -n;
  } else {
    ndv = -ndv;
  }
  const float tf = static_cast<float>(h.t);
  const Eigen::Vector3f p = ctx.o_f + tf * h.d;
  const float footprint = tf * ctx.inv_fx / std::max(0.15f, ndv);
  const float albedo = m.texture->sample(h.u, h.v, footprint);
  Eigen::Vector2f base, sun;
  ctx.light(m, p, n, h.d, &base, &sun);
  const float lit = ctx.lit(m, p);
  return albedo * (base.x() + sun.x() * lit) + (base.y() + sun.y() * lit);
}

void CameraRenderer::shadeBlock(const FrameContext& ctx, const PixelHit* const h[4], float value[4]) const {
  // The block centre: the mean of the four hit points (on the face) and of the four rays.
  // Only the sun's shadow factor is looked up per pixel (shadow edges can be sharp).
  const FrameContext::Shade& m = ctx.shades[h[0]->material];
  Eigen::Vector3f p = Eigen::Vector3f::Zero(), d = Eigen::Vector3f::Zero();
  Eigen::Vector3f q[4];
  float tf[4];
  for (int k = 0; k < 4; ++k) {
    tf[k] = static_cast<float>(h[k]->t);
    q[k] = ctx.o_f + tf[k] * h[k]->d;
    p += q[k];
    d += h[k]->d;
  }
  p *= 0.25f;
  d.normalize();
  Eigen::Vector3f n = h[0]->n;
  if (n.dot(d) > 0.f) n = -n;
  Eigen::Vector2f base, sun;
  ctx.light(m, p, n, d, &base, &sun);
  const bool shadowed = m.receives_shadow && ctx.sun_intensity > 0.f;
  for (int k = 0; k < 4; ++k) {
    const float ndv = -n.dot(h[k]->d);
    const float footprint = tf[k] * ctx.inv_fx / std::max(0.15f, ndv);
    const float lit = shadowed ? ctx.lit(m, q[k]) : 1.f;
    value[k] = m.texture->sample(h[k]->u, h[k]->v, footprint) * (base.x() + sun.x() * lit) + (base.y() + sun.y() * lit);
  }
}

void CameraRenderer::renderTileRow(const FrameContext& ctx, int tile_row, std::vector<int>& cand,
                                   std::vector<Candidate>& order, std::vector<PixelHit>& hits) const {
  const int W = intrinsics_.width, H = intrinsics_.height;
  const World& world = *ctx.world;
  const double fx = intrinsics_.fx;
  const int v0 = tile_row * kTile, v1 = std::min(H, v0 + kTile);
  std::vector<Plane> planes(4);
  for (int u0 = 0; u0 < W; u0 += kTile) {
    const int u1 = std::min(W, u0 + kTile);
    // Tile frustum from its (slightly enlarged) corner rays.
    const double ua = u0 - 1.0, ub = u1 + 0.0, va = v0 - 1.0, vb = v1 + 0.0;
    Vec3 c[4] = {Vec3((ua - intrinsics_.cx) / fx, (va - intrinsics_.cy) / intrinsics_.fy, 1.0),
                 Vec3((ub - intrinsics_.cx) / fx, (va - intrinsics_.cy) / intrinsics_.fy, 1.0),
                 Vec3((ub - intrinsics_.cx) / fx, (vb - intrinsics_.cy) / intrinsics_.fy, 1.0),
                 Vec3((ua - intrinsics_.cx) / fx, (vb - intrinsics_.cy) / intrinsics_.fy, 1.0)};
    const Vec3 centre = ctx.R * (c[0] + c[1] + c[2] + c[3]);
    for (Vec3& x : c) x = ctx.R * x;
    for (int k = 0; k < 4; ++k) {
      Vec3 n = c[k].cross(c[(k + 1) % 4]);
      if (n.dot(centre) < 0.0) n = -n;
      planes[k].n = n;
      planes[k].d = -n.dot(ctx.o);
    }
    world.bvh().queryFrustum(planes, cand);
    order.clear();
    for (int idx : cand)
      for (int j = ctx.first[idx]; j < ctx.first[idx + 1]; ++j) order.push_back(ctx.table[j]);
    for (std::size_t k = 0; k < ctx.movers.size(); ++k) {
      bool out = false;
      for (const Plane& p : planes) {
        const auto& b = ctx.mover_bounds[k];
        const Vec3 far(p.n.x() >= 0 ? b.max().x() : b.min().x(), p.n.y() >= 0 ? b.max().y() : b.min().y(),
                       p.n.z() >= 0 ? b.max().z() : b.min().z());
        if (p.n.dot(far) + p.d < 0.0) {
          out = true;
          break;
        }
      }
      if (!out)
        for (int j = ctx.mover_first[k]; j < ctx.mover_first[k + 1]; ++j) order.push_back(ctx.mover_table[j]);
    }
    std::sort(order.begin(), order.end());
    // A nearest quad that covers the whole tile: every pixel's nearest hit (see coversTile).
    if (coversTile(ctx, order, u0, u1 - 1, v0, v1 - 1)) {
      order.resize(1);
      order[0].min_dist = 0.0;
    }
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) castPixel(ctx, order, u, v, hits[(v - v0) * kTile + (u - u0)]);

    // Shading by 2x2 blocks; then depth, exposure, noise.
    for (int v = v0; v < v1; v += 2) {
      for (int u = u0; u < u1; u += 2) {
        const int nu = std::min(2, u1 - u), nv = std::min(2, v1 - v);
        const PixelHit* h[4] = {&hits[(v - v0) * kTile + (u - u0)], nullptr, nullptr, nullptr};
        if (nu > 1) h[1] = h[0] + 1;
        if (nv > 1) h[2] = h[0] + kTile;
        if (nu > 1 && nv > 1) h[3] = h[2] + 1;
        float value[4] = {0.f, 0.f, 0.f, 0.f};
        const int s = h[0]->surface;
        if (block_shading_ && h[3] != nullptr && s >= 0 && h[1]->surface == s && h[2]->surface == s && h[3]->surface == s) {
          shadeBlock(ctx, h, value);
        } else {
          for (int k = 0; k < 4; ++k)
            if (h[k] != nullptr) value[k] = shadePixel(ctx, *h[k]);
        }
        for (int k = 0; k < 4; ++k) {
          if (h[k] == nullptr) continue;
          const int pu = u + (k & 1), pv = v + (k >> 1);
          const std::size_t pix = static_cast<std::size_t>(pv) * W + pu;
          if (ctx.depth != nullptr)
            ctx.depth->ptr<float>(pv)[pu] = h[k]->found ? static_cast<float>(h[k]->t * dirs_[pix].z())
                                                        : std::numeric_limits<float>::quiet_NaN();
          const float g = value[k] * ctx.grey_scale + noise_[(ctx.noise_offset + pix) & (kNoiseSize - 1)];
          ctx.image->ptr<std::uint8_t>(pv)[pu] =
              static_cast<std::uint8_t>(g <= 0.f ? 0.f : (g >= 255.f ? 255.f : g + 0.5f));
        }
      }
    }
  }
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
