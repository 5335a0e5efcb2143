#include "dynamic_fusion_slam/core/lidar/preprocessing.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <utility>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

namespace {
constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kDeg = M_PI / 180.0;

double wrapTwoPi(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}
}  // namespace

std::string PreprocessOptions::validate() const {
  std::ostringstream s;
  if (!(min_range >= 0.0)) s << "min_range must be >= 0; ";
  if (!(max_range > min_range)) s << "max_range must be > min_range; ";
  if (num_rings < 1 || num_rings > 1024) s << "num_rings must be in [1, 1024]; ";
  if (!(vertical_fov_max_deg > vertical_fov_min_deg) || vertical_fov_min_deg < -90.0 ||
      vertical_fov_max_deg > 90.0) {
    s << "vertical FOV must satisfy -90 <= min < max <= 90 deg; ";
  }
  if (!(sweep_period > 0.0)) s << "sweep_period must be > 0; ";
  if (!(max_sweep_duration >= sweep_period)) s << "max_sweep_duration must be >= sweep_period; ";
  return s.str();
}

int ringFromElevation(double x, double y, double z, const PreprocessOptions& opt) {
  const double el = std::atan2(z, std::hypot(x, y)) / kDeg;
  if (opt.num_rings == 1) return 0;
  const double spacing = (opt.vertical_fov_max_deg - opt.vertical_fov_min_deg) / (opt.num_rings - 1);
  const double f = (el - opt.vertical_fov_min_deg) / spacing;
  const long r = std::lround(f);
  if (r < 0 || r >= opt.num_rings) return -1;
  return static_cast<int>(r);
}

std::uint64_t sweepHash(const LidarSweep& sweep) {
  std::uint64_t h = 1469598103934665603ULL;
  constexpr std::uint64_t kPrime = 1099511628211ULL;
  const auto mix = [&h](const void* data, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * kPrime;
  };
  for (const LidarPoint& p : sweep.points) {
    const float f[5] = {p.x, p.y, p.z, p.intensity, p.time};
    mix(f, sizeof(f));
    mix(&p.ring, sizeof(p.ring));
  }
  const std::uint64_t n = sweep.points.size();
  mix(&n, sizeof(n));
  return h;
}

bool organizeSweep(const LidarSweep& sweep, const PreprocessOptions& opt, OrganizedScan* out,
                   PreprocessStats* stats, std::string* reason) {
  PreprocessStats st;
  st.input_points = sweep.points.size();
  out->stamp = sweep.stamp;
  out->duration = 0.0;
  out->rings.assign(static_cast<std::size_t>(std::max(opt.num_rings, 1)), {});
  for (auto& r : out->rings) r.reserve(sweep.points.size() / out->rings.size() + 16);
  auto fail = [&](const std::string& why) {
    if (reason) *reason = why;
    if (stats) *stats = st;
    for (auto& r : out->rings) r.clear();
    return false;
  };
  if (sweep.points.empty()) return fail("empty sweep");
  if (!std::isfinite(sweep.stamp)) return fail("non-finite sweep stamp");

  // Are the per-point times usable as a whole? (A driver that fills zeros or garbage is
  // treated like one that gives no times.)
  bool use_time = sweep.has_time;
  if (use_time) {
    float tmin = 0.f, tmax = 0.f;
    bool first = true;
    for (const auto& p : sweep.points) {
      if (!std::isfinite(p.time) || p.time < 0.f || p.time > opt.max_sweep_duration) {
        use_time = false;
        st.note = "per-point time out of [0, max_sweep_duration] or not finite: times from azimuth";
        break;
      }
      if (first) {
        tmin = tmax = p.time;
        first = false;
      }
      tmin = std::min(tmin, p.time);
      tmax = std::max(tmax, p.time);
    }
    if (use_time && !(tmax > tmin)) {
      use_time = false;
      st.note = "all per-point times identical: times from azimuth";
    }
  } else {
    st.note = "no per-point time field: times from azimuth";
  }
  st.time_recovered = !use_time;
  st.ring_recovered = !sweep.has_ring;
  if (!sweep.has_ring) st.note += std::string(st.note.empty() ? "" : "; ") + "no ring field: rings from elevation";

  const double min_r2 = opt.min_range * opt.min_range;
  const double max_r2 = opt.max_range * opt.max_range;
  double start_az = 0.0;
  bool have_start = false;
  for (const auto& p : sweep.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      ++st.non_finite;
      continue;
    }
    const double r2 = double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z;
    if (r2 < min_r2 || r2 > max_r2) {
      ++st.out_of_range;
      continue;
    }
    int ring;
    if (sweep.has_ring) {
      ring = p.ring;
      if (ring >= opt.num_rings) {
        ++st.bad_ring;
        continue;
      }
    } else {
      ring = ringFromElevation(p.x, p.y, p.z, opt);
      if (ring < 0) {
        ++st.out_of_fov;
        continue;
      }
    }
    ScanPoint q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.intensity = std::isfinite(p.intensity) ? p.intensity : 0.f;
    q.range = static_cast<float>(std::sqrt(r2));
    q.azimuth = static_cast<float>(std::atan2(double(p.y), double(p.x)));
    q.ring = static_cast<std::uint16_t>(ring);
    if (use_time) {
      q.time = p.time;
    } else {
      if (!have_start) {
        start_az = q.azimuth;
        have_start = true;
      }
      const double swept = opt.clockwise ? wrapTwoPi(start_az - q.azimuth) : wrapTwoPi(q.azimuth - start_az);
      q.time = static_cast<float>(swept / kTwoPi * opt.sweep_period);
    }
    out->duration = std::max(out->duration, static_cast<double>(q.time));
    out->rings[static_cast<std::size_t>(ring)].push_back(q);
    ++st.kept_points;
  }
  if (st.kept_points == 0) {
    if (st.non_finite == st.input_points) return fail("all points are NaN/Inf");
    std::ostringstream s;
    s << "no usable point (" << st.non_finite << " non-finite, " << st.out_of_range
      << " out of range, " << st.out_of_fov << " outside the FOV, " << st.bad_ring << " bad ring)";
    return fail(s.str());
  }
  auto by_time = [](const ScanPoint& a, const ScanPoint& b) { return a.time < b.time; };
  for (auto& ring : out->rings) {
    // Drivers deliver rings in firing order: sort only when they are not.
    if (!std::is_sorted(ring.begin(), ring.end(), by_time)) std::stable_sort(ring.begin(), ring.end(), by_time);
  }
  if (stats) *stats = st;
  return true;
}

Cloud::Ptr toCloud(const OrganizedScan& scan) {
  Cloud::Ptr c(new Cloud);
  c->reserve(scan.size());
  for (const auto& ring : scan.rings) {
    for (const auto& p : ring) {
      PointT q;
      q.x = p.x;
      q.y = p.y;
      q.z = p.z;
      q.intensity = p.intensity;
      c->push_back(q);
    }
  }
  return c;
}

Cloud::Ptr voxelDownsample(const Cloud& in, double leaf) {
  Cloud::Ptr out(new Cloud);
  if (!(leaf > 0.0)) {
    *out = in;
    return out;
  }
  constexpr std::int64_t kHalf = 1 << 20;  // 21 bits per axis
  const double inv = 1.0 / leaf;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys;
  keys.reserve(in.size());
  for (std::uint32_t i = 0; i < in.size(); ++i) {
    const auto& p = in[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const std::int64_t ix = static_cast<std::int64_t>(std::floor(p.x * inv)) + kHalf;
    const std::int64_t iy = static_cast<std::int64_t>(std::floor(p.y * inv)) + kHalf;
    const std::int64_t iz = static_cast<std::int64_t>(std::floor(p.z * inv)) + kHalf;
    if (ix < 0 || iy < 0 || iz < 0 || ix >= 2 * kHalf || iy >= 2 * kHalf || iz >= 2 * kHalf) continue;
    keys.emplace_back((static_cast<std::uint64_t>(ix) << 42) | (static_cast<std::uint64_t>(iy) << 21) |
                          static_cast<std::uint64_t>(iz),
                      i);
  }
  std::sort(keys.begin(), keys.end());
  out->reserve(keys.size() / 2 + 1);
  for (std::size_t a = 0; a < keys.size();) {
    std::size_t b = a;
    double sx = 0, sy = 0, sz = 0, si = 0;
    while (b < keys.size() && keys[b].first == keys[a].first) {
      const auto& p = in[keys[b].second];
      sx += p.x;
      sy += p.y;
      sz += p.z;
      si += p.intensity;
      ++b;
    }
    const double n = static_cast<double>(b - a);
    PointT q;
    q.x = static_cast<float>(sx / n);
    q.y = static_cast<float>(sy / n);
    q.z = static_cast<float>(sz / n);
    q.intensity = static_cast<float>(si / n);
    out->push_back(q);
    a = b;
  }
  return out;
}

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
