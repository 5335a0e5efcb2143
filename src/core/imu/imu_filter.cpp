#include "dynamic_fusion_slam/core/imu/imu_filter.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

namespace {

double medianOf(std::vector<double>& v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
  const double hi = v[mid];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<long>(mid));
  return 0.5 * (lo + hi);
}

}  // namespace

const char* imuVerdictName(ImuVerdict v) {
  switch (v) {
    case ImuVerdict::Accepted: return "accepted";
    case ImuVerdict::Replaced: return "replaced";
    case ImuVerdict::Flagged: return "flagged";
    case ImuVerdict::DroppedSpike: return "dropped_spike";
    case ImuVerdict::DroppedNonFinite: return "dropped_non_finite";
    case ImuVerdict::DroppedAbsurd: return "dropped_absurd";
    case ImuVerdict::DroppedOutOfOrder: return "dropped_out_of_order";
    case ImuVerdict::DroppedDuplicate: return "dropped_duplicate";
  }
  return "unknown";
}

std::string ImuFilterOptions::validate() const {
  std::ostringstream err;
  if (!std::isfinite(nominal_period)) err << "nominal_period must be finite; ";
  if (!(gap_factor > 1.0) || !std::isfinite(gap_factor)) err << "gap_factor must be > 1; ";
  if (!(burst_factor > 0.0 && burst_factor < 1.0)) err << "burst_factor must be in (0, 1); ";
  if (spike_window != 0 && spike_window < 3) err << "spike_window must be 0 (off) or >= 3; ";
  if (!(spike_mad_k > 0.0) || !std::isfinite(spike_mad_k)) err << "spike_mad_k must be > 0; ";
  if (!(min_gyro_deviation >= 0.0) || !std::isfinite(min_gyro_deviation))
    err << "min_gyro_deviation must be >= 0; ";
  if (!(min_accel_deviation >= 0.0) || !std::isfinite(min_accel_deviation))
    err << "min_accel_deviation must be >= 0; ";
  if (stats_window < 2) err << "stats_window must be >= 2; ";
  if (!(max_rate > 0.0)) err << "max_rate must be > 0; ";
  if (!(max_accel > 0.0)) err << "max_accel must be > 0; ";
  return err.str();
}

ImuFilter::ImuFilter(const ImuFilterOptions& options) : options_(options) {}

void ImuFilter::setBiases(const Vec3& gyro_bias, const Vec3& accel_bias) {
  if (gyro_bias.allFinite()) bg_ = gyro_bias;
  if (accel_bias.allFinite()) ba_ = accel_bias;
}

void ImuFilter::reset() {
  gate_window_.clear();
  stats_window_.clear();
  intervals_.clear();
  have_last_ = false;
  last_t_ = 0.0;
  counts_ = ImuHealth();
}

double ImuFilter::period() const {
  if (options_.nominal_period > 0.0) return options_.nominal_period;
  if (intervals_.size() < 5) return 0.0;
  std::vector<double> v(intervals_.begin(), intervals_.end());
  return medianOf(v);
}

bool ImuFilter::gate(const Vec3& x, bool gyro, Vec3* median) const {
  const std::size_t n = gate_window_.size();
  std::vector<double> buf(n);
  for (int a = 0; a < 3; ++a) {
    for (std::size_t k = 0; k < n; ++k)
      buf[k] = gyro ? gate_window_[k].gyro[a] : gate_window_[k].accel[a];
    (*median)[a] = medianOf(buf);
  }
  const double floor = gyro ? options_.min_gyro_deviation : options_.min_accel_deviation;
  auto flagged = [&](const std::vector<double>& values, double value) {
    std::vector<double> v = values;
    const double med = medianOf(v);
    for (double& e : v) e = std::abs(e - med);
    const double mad = medianOf(v);
    const double threshold = std::max(options_.spike_mad_k * 1.4826 * mad, floor);
    return std::abs(value - med) > threshold;
  };
  if (options_.gate_per_axis) {
    for (int a = 0; a < 3; ++a) {
      for (std::size_t k = 0; k < n; ++k)
        buf[k] = gyro ? gate_window_[k].gyro[a] : gate_window_[k].accel[a];
      if (flagged(buf, x[a])) return true;
    }
    return false;
  }
  for (std::size_t k = 0; k < n; ++k)
    buf[k] = gyro ? gate_window_[k].gyro.norm() : gate_window_[k].accel.norm();
  return flagged(buf, x.norm());
}

ImuFilterResult ImuFilter::process(const ImuSample& raw) {
  ImuFilterResult r;
  r.sample = raw;
  ++counts_.total;
  auto drop = [&](ImuVerdict v) {
    r.verdict = v;
    ++counts_.dropped;
    return r;
  };
  if (!std::isfinite(raw.t) || !raw.gyro.allFinite() || !raw.accel.allFinite()) {
    ++counts_.non_finite;
    return drop(ImuVerdict::DroppedNonFinite);
  }
  if (raw.gyro.norm() > options_.max_rate || raw.accel.norm() > options_.max_accel) {
    ++counts_.absurd;
    return drop(ImuVerdict::DroppedAbsurd);
  }
  if (have_last_ && raw.t <= last_t_) {
    ++counts_.out_of_order;
    return drop(raw.t == last_t_ ? ImuVerdict::DroppedDuplicate : ImuVerdict::DroppedOutOfOrder);
  }

  // Stamp statistics: the interval to the previous in-order sample.
  if (have_last_) {
    r.dt = raw.t - last_t_;
    const double T = period();
    if (T > 0.0) {
      r.gap_before = r.dt > options_.gap_factor * T;
      r.burst = r.dt < options_.burst_factor * T;
      counts_.gaps += r.gap_before ? 1 : 0;
      counts_.bursts += r.burst ? 1 : 0;
    }
    counts_.max_interval = std::max(counts_.max_interval, r.dt);
    intervals_.push_back(r.dt);
    while (static_cast<int>(intervals_.size()) > options_.stats_window) intervals_.pop_front();
  }
  have_last_ = true;
  last_t_ = raw.t;
  counts_.last_stamp = raw.t;

  // Spike gate against the trailing window of raw samples.
  ImuSample out = raw;
  const int w = options_.spike_window;
  if (w >= 3 && static_cast<int>(gate_window_.size()) >= w) {
    Vec3 med_g, med_a;
    r.gyro_spike = gate(raw.gyro, true, &med_g);
    r.accel_spike = gate(raw.accel, false, &med_a);
    if (r.gyro_spike || r.accel_spike) {
      ++counts_.spikes;
      if (options_.spike_action == SpikeAction::Drop) {
        gate_window_.push_back(raw);
        gate_window_.pop_front();
        return drop(ImuVerdict::DroppedSpike);
      }
      if (options_.spike_action == SpikeAction::Replace) {
        if (r.gyro_spike) out.gyro = med_g;
        if (r.accel_spike) out.accel = med_a;
        r.verdict = ImuVerdict::Replaced;
        ++counts_.replaced;
      } else {
        r.verdict = ImuVerdict::Flagged;
      }
    }
  }
  if (w >= 3) {
    gate_window_.push_back(raw);
    while (static_cast<int>(gate_window_.size()) > w) gate_window_.pop_front();
  }

  stats_window_.push_back(out);
  while (static_cast<int>(stats_window_.size()) > options_.stats_window) stats_window_.pop_front();
  ++counts_.usable;

  if (options_.debias) {
    out.gyro -= bg_;
    out.accel -= ba_;
  }
  r.sample = out;
  return r;
}

ImuHealth ImuFilter::health() const {
  ImuHealth h = counts_;
  const std::size_t n = stats_window_.size();
  h.window_samples = static_cast<int>(n);
  if (!intervals_.empty()) {
    std::vector<double> v(intervals_.begin(), intervals_.end());
    const double med = medianOf(v);
    h.rate_hz = med > 0.0 ? 1.0 / med : 0.0;
  }
  if (n == 0) return h;
  Vec3 mg = Vec3::Zero(), ma = Vec3::Zero();
  for (const ImuSample& s : stats_window_) {
    mg += s.gyro;
    ma += s.accel;
  }
  mg /= static_cast<double>(n);
  ma /= static_cast<double>(n);
  h.gyro_mean = mg;
  h.accel_mean = ma;
  if (n < 2) return h;
  Vec3 vg = Vec3::Zero(), va = Vec3::Zero(), dg = Vec3::Zero(), da = Vec3::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    vg += (stats_window_[k].gyro - mg).cwiseAbs2();
    va += (stats_window_[k].accel - ma).cwiseAbs2();
    if (k >= 2) {
      const ImuSample& a = stats_window_[k - 2];
      const ImuSample& b = stats_window_[k - 1];
      const ImuSample& c = stats_window_[k];
      dg += (c.gyro - 2.0 * b.gyro + a.gyro).cwiseAbs2();
      da += (c.accel - 2.0 * b.accel + a.accel).cwiseAbs2();
    }
  }
  const double nm1 = static_cast<double>(n - 1);
  h.gyro_std = (vg / nm1).cwiseSqrt();
  h.accel_std = (va / nm1).cwiseSqrt();
  // Second differences of white noise have six times its variance; smooth motion (a linear
  // trend over three samples) cancels.
  if (n >= 3) {
    const double nd = static_cast<double>(n - 2);
    h.gyro_noise = (dg / (6.0 * nd)).cwiseSqrt();
    h.accel_noise = (da / (6.0 * nd)).cwiseSqrt();
  }
  return h;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
