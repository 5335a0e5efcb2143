#include "dynamic_fusion_slam/core/lidar/feature_extraction.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <utility>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

namespace {
float wrapPi(float a) {
  while (a > static_cast<float>(M_PI)) a -= static_cast<float>(2.0 * M_PI);
  while (a < -static_cast<float>(M_PI)) a += static_cast<float>(2.0 * M_PI);
  return a;
}

enum : unsigned char { kFree = 0, kBlocked = 1, kSuppressed = 2 };

void push(Cloud& c, const ScanPoint& p) {
  PointT q;
  q.x = p.x;
  q.y = p.y;
  q.z = p.z;
  q.intensity = p.intensity;
  c.push_back(q);
}
}  // namespace

std::string FeatureOptions::validate() const {
  std::ostringstream s;
  if (half_window < 1 || half_window > 20) s << "half_window must be in [1, 20]; ";
  if (sectors_per_ring < 1) s << "sectors_per_ring must be >= 1; ";
  if (max_edges_per_sector < 0 || max_planes_per_sector < 1) s << "per-sector counts must be >= 0 / >= 1; ";
  if (!(plane_threshold > 0.0 && plane_threshold < edge_threshold && edge_threshold < 1.0)) {
    s << "need 0 < plane_threshold < edge_threshold < 1; ";
  }
  if (!(occlusion_ratio > 0.0)) s << "occlusion_ratio must be > 0; ";
  if (!(gap_factor > 1.0)) s << "gap_factor must be > 1; ";
  if (!(grazing_factor > 1.0)) s << "grazing_factor must be > 1; ";
  if (!(min_range >= 0.0)) s << "min_range must be >= 0; ";
  return s.str();
}

FeatureSet extractFeatures(const OrganizedScan& scan, const FeatureOptions& opt, FeatureStats* stats) {
  FeatureSet out;
  FeatureStats st;
  const int k = opt.half_window;
  std::vector<float> curv, steps;
  std::vector<unsigned char> brk;
  std::vector<unsigned char> state;
  std::vector<std::pair<float, int>> order;
  for (const auto& ring : scan.rings) {
    const int n = static_cast<int>(ring.size());
    if (n < 2 * k + 3) continue;
    // Nominal azimuth step of this ring (median of the steps between neighbours).
    steps.resize(static_cast<std::size_t>(n - 1));
    for (int i = 0; i + 1 < n; ++i) steps[i] = std::abs(wrapPi(ring[i + 1].azimuth - ring[i].azimuth));
    std::nth_element(steps.begin(), steps.begin() + (n - 1) / 2, steps.end());
    const float step = std::max(steps[(n - 1) / 2], 1e-5f);

    state.assign(static_cast<std::size_t>(n), kFree);
    auto block = [&](int a, int b) {
      for (int j = std::max(a, 0); j <= std::min(b, n - 1); ++j) {
        if (state[j] != kBlocked) ++st.occluded;
        state[j] = kBlocked;
      }
    };
    // brk[i]: discontinuity between i and i+1 (curvature windows stop there).
    brk.assign(static_cast<std::size_t>(n), 0);
    for (int i = 0; i + 1 < n; ++i) {
      const ScanPoint& a = ring[i];
      const ScanPoint& b = ring[i + 1];
      const float daz = std::abs(wrapPi(b.azimuth - a.azimuth));
      if (daz > opt.gap_factor * step) {  // missing returns: neither side is trustworthy
        brk[i] = 1;
        block(i - 1, i + 2);
        continue;
      }
      const float jump = b.range - a.range;
      if (std::abs(jump) > opt.occlusion_ratio * std::min(a.range, b.range)) {
        brk[i] = 1;
        // The far side may be shadowed by the near object: its points are unreliable. The
        // near side keeps its boundary point, an edge of the foreground object.
        if (jump < 0) {
          block(i - k, i);
        } else {
          block(i + 1, i + 1 + k);
        }
      }
    }
    for (int i = 1; i + 1 < n; ++i) {
      if (state[i] == kBlocked) continue;
      const ScanPoint& p = ring[i];
      const float lim = static_cast<float>(opt.grazing_factor) * p.range * step;
      const float lim2 = lim * lim;
      auto d2 = [](const ScanPoint& u, const ScanPoint& v) {
        return (u.x - v.x) * (u.x - v.x) + (u.y - v.y) * (u.y - v.y) + (u.z - v.z) * (u.z - v.z);
      };
      if (d2(p, ring[i - 1]) > lim2 && d2(p, ring[i + 1]) > lim2) {
        state[i] = kBlocked;
        ++st.grazing;
      }
    }
    curv.assign(static_cast<std::size_t>(n), -1.f);
    for (int i = k; i < n - k; ++i) {
      if (state[i] == kBlocked) continue;
      const ScanPoint& p = ring[i];
      if (p.range < opt.min_range) continue;
      float sx = 0, sy = 0, sz = 0, sn = 0;
      int used = 0;
      auto add = [&](int j) {
        const float dx = ring[j].x - p.x, dy = ring[j].y - p.y, dz = ring[j].z - p.z;
        sx += dx;
        sy += dy;
        sz += dz;
        sn += std::sqrt(dx * dx + dy * dy + dz * dz);
        ++used;
      };
      for (int j = i - 1; j >= i - k && !brk[j]; --j) add(j);
      for (int j = i + 1; j <= i + k && !brk[j - 1]; ++j) add(j);
      if (used < k) continue;  // too close to a discontinuity on both sides
      if (!(sn > 1e-6f)) continue;
      curv[i] = std::sqrt(sx * sx + sy * sy + sz * sz) / sn;
      ++st.candidates;
      if (curv[i] > opt.edge_threshold) push(*out.map_edges, p);
      if (curv[i] < opt.plane_threshold) push(*out.map_planes, p);
    }
    const int span = n - 2 * k;
    for (int s = 0; s < opt.sectors_per_ring; ++s) {
      const int a = k + span * s / opt.sectors_per_ring;
      const int b = k + span * (s + 1) / opt.sectors_per_ring;
      order.clear();
      for (int i = a; i < b; ++i) {
        if (curv[i] >= 0.f) order.emplace_back(curv[i], i);
      }
      std::sort(order.begin(), order.end(), [](const auto& u, const auto& v) { return u.first > v.first; });
      int edges = 0;
      for (const auto& oi : order) {
        const int i = oi.second;
        if (edges >= opt.max_edges_per_sector || curv[i] <= opt.edge_threshold) break;
        if (state[i] != kFree) continue;
        push(*out.edges, ring[i]);
        ++edges;
        for (int j = std::max(i - k, 0); j <= std::min(i + k, n - 1); ++j) {
          if (state[j] == kFree) state[j] = kSuppressed;
        }
      }
      int planes = 0;
      for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const int i = it->second;
        if (planes >= opt.max_planes_per_sector || curv[i] >= opt.plane_threshold) break;
        if (state[i] != kFree) continue;
        push(*out.planes, ring[i]);
        ++planes;
        for (int j = std::max(i - 2, 0); j <= std::min(i + 2, n - 1); ++j) {
          if (state[j] == kFree) state[j] = kSuppressed;
        }
      }
    }
  }
  st.edges = out.edges->size();
  st.planes = out.planes->size();
  if (stats) *stats = st;
  return out;
}

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
