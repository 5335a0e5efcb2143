/**
 * @file camera_shading.h
 * @brief Internal to the camera renderer: the float lighting terms (Blinn-Phong specular and
 * four point lights in SSE lanes). Units as in world.h (world frame, metres).
 */
#pragma once

#include <Eigen/Core>

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dynamic_fusion_slam {
namespace core {
namespace sim {
namespace shading {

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

}  // namespace shading
}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
