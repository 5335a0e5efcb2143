#include "dynamic_fusion_slam/core/sim/camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

namespace {
constexpr int kTile = 16;
constexpr int kMaxLights = 4;
constexpr std::size_t kNoiseSize = 1u << 20;
/// Blinn-Phong term (n.h/|h|)^(2^k) without a square root; 0 when negligible.
inline double specular(const Vec3& n, const Vec3& h, int k) {
  const double nh = n.dot(h);
  if (nh <= 0.0) return 0.0;
  double s2 = nh * nh / h.squaredNorm();  // cos^2
  if (s2 < 0.6) return 0.0;                // cos < 0.77: below 2% for k >= 4
  for (int i = 1; i < k; ++i) s2 *= s2;
  return s2;
}
}  // namespace

/// A tile's candidate primitive with per-tile precomputed terms (camera centre fixed).
struct CameraRenderer::Candidate {
  double min_dist = 0.0;  ///< distance from the camera centre to the primitive's bounds
  int kind = 0;           ///< 0 generic, 1 quad, 2 triangle
  int prim = 0;           ///< >= 0 static index, < 0: -1 - mover index
  Vec3 a, b, c;           ///< quad: n, e1/|e1|, e2/|e2|; triangle: e2 x e1, e2 x tv, tv x e1
  double k0 = 0, k1 = 0, k2 = 0, k3 = 0, k4 = 0;
  bool operator<(const Candidate& o) const { return min_dist < o.min_dist; }
};

/// Everything one frame needs, shared read-only by the threads.
struct CameraRenderer::FrameContext {
  const World* world = nullptr;
  Mat3 R;                    ///< world_from_camera
  Vec3 o;                    ///< camera centre in world
  double t = 0.0;
  double exposure = 1.0;
  double max_distance = 200.0;
  std::vector<Primitive> movers;
  std::vector<Eigen::AlignedBox3d> mover_bounds;
  std::vector<PointLight> lights;
  cv::Mat* image = nullptr;
  cv::Mat* depth = nullptr;
  std::size_t noise_offset = 0;
};

CameraRenderer::CameraRenderer(const CameraIntrinsics& intr, double pixel_noise, int threads, std::uint64_t seed)
    : intrinsics_(intr), threads_(std::max(1, threads)), rng_(seed) {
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
  ctx.o = T_world_camera.translation();
  ctx.t = t;
  ctx.exposure = exposure;
  ctx.max_distance = max_distance;
  world.movingPrimitivesAt(t, ctx.movers);
  for (const Primitive& p : ctx.movers) ctx.mover_bounds.push_back(p.bounds());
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
    PointLight L = lights[ranked[k].second];
    L.radius = 1.0 / (L.radius * L.radius);  // per-frame copy: store 1/r^2
    ctx.lights.push_back(L);
  }

  const int tile_rows = (H + kTile - 1) / kTile;
  auto work = [&](int first) {
    std::vector<int> scratch;
    std::vector<Candidate> order;
    for (int r = first; r < tile_rows; r += threads_) renderTileRow(ctx, r, scratch, order);
  };
  if (threads_ == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int k = 1; k < threads_; ++k) pool.emplace_back(work, k);
    work(0);
    for (std::thread& th : pool) th.join();
  }
}

void CameraRenderer::renderTileRow(const FrameContext& ctx, int tile_row, std::vector<int>& cand,
                                   std::vector<Candidate>& order) const {
  const int W = intrinsics_.width, H = intrinsics_.height;
  const World& world = *ctx.world;
  const auto& prims = world.primitives();
  const auto& mats = world.materials();
  const auto& texs = world.textures();
  const Lighting& lighting = world.lighting();
  const Vec3 sun = lighting.sun_direction;
  const double fx = intrinsics_.fx;
  const int v0 = tile_row * kTile, v1 = std::min(H, v0 + kTile);
  const Eigen::Matrix3f Rf = ctx.R.cast<float>();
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
    auto add = [&](const Primitive& p, const Eigen::AlignedBox3d& box, int id) {
      Candidate k;
      k.min_dist = box.exteriorDistance(ctx.o);
      k.prim = id;
      if (p.type == PrimitiveType::Quad) {
        k.kind = 1;
        k.a = p.normal;
        k.b = p.e1 / p.len1;
        k.c = p.e2 / p.len2;
        k.k0 = p.normal.dot(p.p0 - ctx.o);
        k.k1 = (ctx.o - p.p0).dot(k.b);
        k.k2 = (ctx.o - p.p0).dot(k.c);
        k.k3 = p.len1;
        k.k4 = p.len2;
      } else if (p.type == PrimitiveType::Triangle) {
        const Vec3 tv = ctx.o - p.p0;
        k.kind = 2;
        k.a = p.e2.cross(p.e1);
        k.b = p.e2.cross(tv);
        k.c = tv.cross(p.e1);
        k.k0 = p.e2.dot(k.c);
      }
      order.push_back(k);
    };
    for (int idx : cand) add(prims[idx], prims[idx].bounds(), idx);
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
      if (!out) add(ctx.movers[k], ctx.mover_bounds[k], -1 - static_cast<int>(k));
    }
    std::sort(order.begin(), order.end());

    for (int v = v0; v < v1; ++v) {
      std::uint8_t* img_row = ctx.image->ptr<std::uint8_t>(v);
      float* depth_row = ctx.depth != nullptr ? ctx.depth->ptr<float>(v) : nullptr;
      for (int u = u0; u < u1; ++u) {
        const std::size_t pix = static_cast<std::size_t>(v) * W + u;
        const Eigen::Vector3f& dc = dirs_[pix];
        Ray ray;
        ray.o = ctx.o;
        ray.d = (Rf * dc).cast<double>();
        const Vec3& d = ray.d;
        double best = ctx.max_distance;
        Hit hit, tmp;
        const Candidate* win = nullptr;
        double win_s = 0.0, win_w = 0.0;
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
            const double inv = 1.0 / det;
            const double ta = k.b.dot(d) * inv;
            if (ta < 0.0 || ta > 1.0) continue;
            const double tb = k.c.dot(d) * inv;
            if (tb < 0.0 || ta + tb > 1.0) continue;
            const double t = k.k0 * inv;
            if (!(t > 1e-4 && t < best)) continue;
            best = t;
            win = &k;
          } else {
            const Primitive& p = k.prim >= 0 ? prims[k.prim] : ctx.movers[-1 - k.prim];
            if (intersect(p, ray, 1e-4, best, tmp)) {
              best = tmp.t;
              hit = tmp;
              win = &k;
            }
          }
        }
        const bool found = win != nullptr;
        if (found && win->kind != 0) {
          const Primitive& p = win->prim >= 0 ? prims[win->prim] : ctx.movers[-1 - win->prim];
          hit.t = best;
          hit.normal = p.normal;
          hit.material = p.material;
          if (win->kind == 1) {
            hit.u = win_s;
            hit.v = win_w;
          } else {
            const Vec3 q = ray.o + best * d;
            hit.u = q.x();
            hit.v = q.y() + 0.37 * q.z();
          }
        }
        double value;
        if (!found) {
          value = lighting.sky < 0.0 ? 0.0 : lighting.sky * (0.85 + 0.15 * std::max(0.0, ray.d.z()));
          if (depth_row != nullptr) depth_row[u] = std::numeric_limits<float>::quiet_NaN();
        } else {
          const Material& m = mats[hit.material];
          Vec3 n = hit.normal;
          double ndv = n.dot(ray.d);
          if (ndv > 0.0) {
            n = -n;
          } else {
            ndv = -ndv;
          }
          const Vec3 p = ray.o + hit.t * ray.d;
          const double footprint = hit.t / (fx * std::max(0.15, ndv));
          const double albedo = texs[m.texture].sample(hit.u, hit.v, footprint);
          double light = lighting.ambient, spec = 0.0;
          const bool shiny = m.specular > 0.0;
          for (const PointLight& L : ctx.lights) {
            const Vec3 lraw = L.position - p;
            const double nl = n.dot(lraw);
            if (nl <= 0.0) continue;
            const double d2 = lraw.squaredNorm();
            const double inv = 1.0 / std::sqrt(d2);
            const double e = L.intensity / (1.0 + d2 * L.radius);  // radius holds 1/r^2 here
            light += e * nl * inv;
            if (shiny) spec += m.specular * e * specular(n, lraw * inv - ray.d, m.shininess_log2);
          }
          if (lighting.sun_intensity > 0.0) {
            const double ndl = n.dot(sun);
            if (ndl > 0.0) {
              const double lit = m.receives_shadow ? world.shadowMap().lit(p.x(), p.y()) : 1.0;
              light += lighting.sun_intensity * ndl * lit;
              if (shiny) spec += m.specular * lighting.sun_intensity * lit * specular(n, sun - ray.d, m.shininess_log2);
            }
          }
          value = albedo * light + spec;
          if (depth_row != nullptr) depth_row[u] = static_cast<float>(hit.t * dc.z());
        }
        const double g = value * ctx.exposure * 255.0 + noise_[(ctx.noise_offset + pix) & (kNoiseSize - 1)];
        img_row[u] = static_cast<std::uint8_t>(g <= 0.0 ? 0.0 : (g >= 255.0 ? 255.0 : g + 0.5));
      }
    }
  }
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
