#include "dynamic_fusion_slam/core/sim/camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

namespace {
constexpr int kTile = 16;
constexpr int kMaxLights = 4;  ///< = the four lanes of addLights4
constexpr std::size_t kNoiseSize = 1u << 20;
/// Blinn-Phong term (n.h/|h|)^(2^k) without a square root; 0 when negligible. Float: the
/// shading figures need ~1e-4 relative precision, the geometry stays in double.
inline float specular(const Eigen::Vector3f& n, const Eigen::Vector3f& h, int k) {
  const float nh = n.dot(h);
  if (nh <= 0.f) return 0.f;
  const float nh2 = nh * nh, hh = h.squaredNorm();
  if (nh2 < 0.6f * hh) return 0.f;  // cos < 0.77: below 2% for k >= 4 (no division needed)
  float s2 = nh2 / hh;              // cos^2
  for (int i = 1; i < k; ++i) s2 *= s2;
  return s2;
}

/// Diffuse and (when shininess_log2 > 0) specular sums of four point lights at surface point
/// p with unit normal n (facing the viewer) and unit view ray d: adds
///   sum_k e_k (n.l_k) / |l_k|  to *diffuse and  sum_k e_k s_k  to *spec,
/// e_k = I_k / (1 + |l_k|^2 / r_k^2), s_k the Blinn-Phong term of specular(), over the lights
/// with n.l_k > 0. Four lanes of SSE (IEEE float ops, so the same figures as the scalar form).
inline void addLights4(const float* lx, const float* ly, const float* lz, const float* li, const float* lr,
                       const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Eigen::Vector3f& d,
                       int shininess_log2, float* diffuse, float* spec) {
#if defined(__SSE2__)
  const __m128 zero = _mm_setzero_ps();
  const __m128 dx = _mm_sub_ps(_mm_loadu_ps(lx), _mm_set1_ps(p.x()));
  const __m128 dy = _mm_sub_ps(_mm_loadu_ps(ly), _mm_set1_ps(p.y()));
  const __m128 dz = _mm_sub_ps(_mm_loadu_ps(lz), _mm_set1_ps(p.z()));
  const __m128 nx = _mm_set1_ps(n.x()), ny = _mm_set1_ps(n.y()), nz = _mm_set1_ps(n.z());
  const __m128 nl = _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, dx), _mm_mul_ps(ny, dy)), _mm_mul_ps(nz, dz));
  const __m128 d2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
  const __m128 inv = _mm_div_ps(_mm_set1_ps(1.f), _mm_sqrt_ps(d2));
  const __m128 e = _mm_div_ps(_mm_loadu_ps(li), _mm_add_ps(_mm_set1_ps(1.f), _mm_mul_ps(d2, _mm_loadu_ps(lr))));
  const __m128 facing = _mm_cmpgt_ps(nl, zero);
  alignas(16) float out[4];
  _mm_store_ps(out, _mm_and_ps(facing, _mm_mul_ps(_mm_mul_ps(e, nl), inv)));
  *diffuse += out[0] + out[1] + out[2] + out[3];
  if (shininess_log2 <= 0) return;
  const __m128 hx = _mm_sub_ps(_mm_mul_ps(dx, inv), _mm_set1_ps(d.x()));
  const __m128 hy = _mm_sub_ps(_mm_mul_ps(dy, inv), _mm_set1_ps(d.y()));
  const __m128 hz = _mm_sub_ps(_mm_mul_ps(dz, inv), _mm_set1_ps(d.z()));
  const __m128 nh = _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, hx), _mm_mul_ps(ny, hy)), _mm_mul_ps(nz, hz));
  const __m128 hh = _mm_add_ps(_mm_add_ps(_mm_mul_ps(hx, hx), _mm_mul_ps(hy, hy)), _mm_mul_ps(hz, hz));
  const __m128 nh2 = _mm_mul_ps(nh, nh);
  const __m128 keep = _mm_and_ps(_mm_and_ps(facing, _mm_cmpgt_ps(nh, zero)),
                                 _mm_cmpge_ps(nh2, _mm_mul_ps(_mm_set1_ps(0.6f), hh)));
  __m128 s2 = _mm_and_ps(keep, _mm_div_ps(nh2, hh));
  for (int i = 1; i < shininess_log2; ++i) s2 = _mm_mul_ps(s2, s2);
  _mm_store_ps(out, _mm_mul_ps(e, s2));
  *spec += out[0] + out[1] + out[2] + out[3];
#else
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3f l = Eigen::Vector3f(lx[k], ly[k], lz[k]) - p;
    const float nl = n.dot(l);
    if (nl <= 0.f) continue;
    const float d2 = l.squaredNorm();
    const float inv = 1.f / std::sqrt(d2);
    const float e = li[k] / (1.f + d2 * lr[k]);
    *diffuse += e * nl * inv;
    if (shininess_log2 > 0) *spec += e * specular(n, l * inv - d, shininess_log2);
  }
#endif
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

bool CameraRenderer::coversTile(const FrameContext& ctx, const std::vector<Candidate>& order, int ua, int ub,
                                int va, int vb) const {
  // The first candidate, a quad, hit by the four corner rays of the tile well inside its
  // edges: the hit points of all the tile's rays lie in the convex hull of the corner hits,
  // hence on the quad, and the largest of their distances is at a corner (|x - o| is convex).
  // If every other candidate's bounds are further than that, none can be nearer anywhere.
  if (order.empty() || order[0].kind != 1) return false;
  const Candidate& k = order[0];
  const Eigen::Matrix3f Rf = ctx.R.cast<float>();
  const int W = intrinsics_.width;
  constexpr double kMargin = 1e-6;  // [m]: float rounding of the in-between rays stays inside
  double t_max = 0.0;
  const int us[2] = {ua, ub}, vs[2] = {va, vb};
  for (int cu = 0; cu < 2; ++cu)
    for (int cv = 0; cv < 2; ++cv) {
      const Vec3 d = (Rf * dirs_[static_cast<std::size_t>(vs[cv]) * W + us[cu]]).cast<double>();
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

void CameraRenderer::renderTileRow(const FrameContext& ctx, int tile_row, std::vector<int>& cand,
                                   std::vector<Candidate>& order) const {
  const int W = intrinsics_.width, H = intrinsics_.height;
  const World& world = *ctx.world;
  const auto& prims = world.primitives();
  const double fx = intrinsics_.fx;
  const float inv_fx = static_cast<float>(1.0 / fx);
  const int v0 = tile_row * kTile, v1 = std::min(H, v0 + kTile);
  const Eigen::Matrix3f Rf = ctx.R.cast<float>();
  std::vector<Plane> planes(4);
  Hit hit, tmp;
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
    // A nearest quad that covers the whole tile: every pixel's nearest hit (see coversTile).
    if (coversTile(ctx, order, u0, u1 - 1, v0, v1 - 1)) {
      order.resize(1);
      order[0].min_dist = 0.0;
    }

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
        float value;
        if (!found) {
          value = ctx.sky < 0.f ? 0.f : ctx.sky * (0.85f + 0.15f * std::max(0.f, static_cast<float>(d.z())));
          if (depth_row != nullptr) depth_row[u] = std::numeric_limits<float>::quiet_NaN();
        } else {
          const FrameContext::Shade& m = ctx.shades[hit.material];
          const Eigen::Vector3f df = d.cast<float>();
          Eigen::Vector3f n = hit.normal.cast<float>();
          float ndv = n.dot(df);
          if (ndv > 0.f) {
            n = -n;
          } else {
            ndv = -ndv;
          }
          const float tf = static_cast<float>(hit.t);
          const Eigen::Vector3f p = ctx.o_f + tf * df;
          const float footprint = tf * inv_fx / std::max(0.15f, ndv);
          const float albedo = m.texture->sample(hit.u, hit.v, footprint);
          float light = ctx.ambient, spec = 0.f;
          const bool shiny = m.specular > 0.f;
          addLights4(ctx.light_x, ctx.light_y, ctx.light_z, ctx.light_i, ctx.light_inv_r2, p, n, df,
                     shiny ? m.shininess_log2 : 0, &light, &spec);
          spec *= m.specular;
          if (ctx.sun_intensity > 0.f) {
            const float ndl = n.dot(ctx.sun);
            if (ndl > 0.f) {
              const float lit = m.receives_shadow ? world.shadowMap().lit(p.x(), p.y()) : 1.f;
              light += ctx.sun_intensity * ndl * lit;
              if (shiny)
                spec += m.specular * ctx.sun_intensity * lit * specular(n, ctx.sun - df, m.shininess_log2);
            }
          }
          value = albedo * light + spec;
          if (depth_row != nullptr) depth_row[u] = static_cast<float>(hit.t * dc.z());
        }
        const float g = value * ctx.grey_scale + noise_[(ctx.noise_offset + pix) & (kNoiseSize - 1)];
        img_row[u] = static_cast<std::uint8_t>(g <= 0.f ? 0.f : (g >= 255.f ? 255.f : g + 0.5f));
      }
    }
  }
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
