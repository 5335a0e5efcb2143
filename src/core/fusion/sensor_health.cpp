#include "dynamic_fusion_slam/core/fusion/sensor_health.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {

HealthOptions HealthOptions::from(const AdaptiveFusionOptions& o) {
  HealthOptions h;
  h.enabled = o.enable_health;
  h.lambda_1 = o.lambda_1;
  h.lambda_2 = o.lambda_2;
  h.lambda_3 = o.lambda_3;
  h.window = o.health_window;
  h.degraded_threshold = o.degraded_threshold;
  h.failed_threshold = o.failed_threshold;
  h.sensor_timeout = o.sensor_timeout;
  h.recovery_frames = o.recovery_frames;
  return h;
}

std::string HealthOptions::validate() const {
  std::ostringstream why;
  for (double l : {lambda_1, lambda_2, lambda_3}) {
    if (!std::isfinite(l) || l < 0.0) { why << "lambda_1..3 must be >= 0; "; break; }
  }
  if (window < 2) why << "window must be >= 2; ";
  if (!std::isfinite(degraded_threshold) || degraded_threshold < 0.0) why << "degraded_threshold must be >= 0; ";
  if (!std::isfinite(failed_threshold) || failed_threshold < degraded_threshold) {
    why << "failed_threshold must be >= degraded_threshold; ";
  }
  if (!std::isfinite(sensor_timeout) || sensor_timeout <= 0.0) why << "sensor_timeout must be > 0; ";
  if (recovery_frames < 1) why << "recovery_frames must be >= 1; ";
  return why.str();
}

SensorHealth::SensorHealth(const HealthOptions& options) : options_(options) {}

void SensorHealth::reset() {
  window_.clear();
  report_ = HealthReport();
  last_stamp_ = -1.0;
  seen_ = false;
  ticked_ = false;
  ignore_next_dropouts_ = false;
  timed_out_ = false;
}

void SensorHealth::setState(SensorState s) {
  if (!options_.enabled) s = SensorState::Healthy;
  if (s != report_.state) report_.changed = true;
  if (s == SensorState::Recovering && report_.state != SensorState::Recovering) {
    report_.consecutive_good = 0;
  }
  report_.state = s;
}

void SensorHealth::recompute() {
  double sq = 0.0, rate = 0.0;
  int nz = 0, npairs = 0, drops = 0;
  double prev = -1.0;
  for (const Entry& e : window_) {
    drops += e.dropouts;
    if (e.z >= 0.0) {
      sq += (e.z - 1.0) * (e.z - 1.0);
      ++nz;
      if (prev >= 0.0) {
        rate += std::abs(e.z - prev);
        ++npairs;
      }
      prev = e.z;
    }
  }
  report_.std_term = nz > 0 ? options_.lambda_1 * std::sqrt(sq / nz) : 0.0;
  report_.rate_term = npairs > 0 ? options_.lambda_2 * rate / npairs : 0.0;
  report_.dropouts = drops;
  report_.dropout_term = options_.lambda_3 * drops;
  report_.h = report_.std_term + report_.rate_term + report_.dropout_term;
}

void SensorHealth::forgetFailureEpisode() {
  // The window's last entry is the usable measurement just added. Everything up to the last
  // entry without a z (an invalid, gated or missing measurement) belongs to the failure; the
  // inputs the first entry after it reports dropped were lost during the failure as well.
  std::size_t last_unusable = window_.size();
  for (std::size_t i = 0; i < window_.size(); ++i) {
    if (window_[i].z < 0.0) last_unusable = i;
  }
  if (last_unusable == window_.size()) return;  // failed by its innovations, not by dropouts
  window_.erase(window_.begin(), window_.begin() + static_cast<std::ptrdiff_t>(last_unusable) + 1);
  if (!window_.empty()) window_.front().dropouts = 0;
  recompute();
}

void SensorHealth::tick(double now) {
  report_.changed = false;
  if (!std::isfinite(now)) return;
  if (!ticked_) {
    ticked_ = true;
    first_tick_ = now;
  }
  const double ref = seen_ ? last_stamp_ : first_tick_;
  if (now - ref > options_.sensor_timeout && !timed_out_ && options_.enabled) {
    timed_out_ = true;
    window_.clear();
    recompute();
    ignore_next_dropouts_ = true;
    setState(SensorState::Failed);
  }
}

bool SensorHealth::update(const HealthObservation& obs) {
  if (!std::isfinite(obs.t) || (seen_ && obs.t < last_stamp_)) return false;
  tick(obs.t);  // a late measurement first times the sensor out
  const bool was_changed = report_.changed;
  Entry e;
  const bool usable = !obs.invalid && !obs.gated && std::isfinite(obs.mahalanobis_sq) &&
                      obs.mahalanobis_sq >= 0.0 && obs.dof >= 1;
  if (usable) {
    e.z = std::sqrt(obs.mahalanobis_sq / obs.dof);
  } else {
    e.dropouts += 1;
  }
  if (!ignore_next_dropouts_) e.dropouts += std::max(0, obs.dropout_count);
  ignore_next_dropouts_ = false;
  window_.push_back(e);
  while (static_cast<int>(window_.size()) > std::max(options_.window, 2)) window_.pop_front();
  last_stamp_ = obs.t;
  seen_ = true;
  timed_out_ = false;
  recompute();

  const double h = report_.h;  // before any forgetting below
  const SensorState before = report_.state;
  switch (before) {
    case SensorState::Healthy:
    case SensorState::Degraded:
      if (h > options_.failed_threshold) setState(SensorState::Failed);
      else if (h > options_.degraded_threshold) setState(SensorState::Degraded);
      else setState(SensorState::Healthy);
      break;
    case SensorState::Failed:
      if (usable) {
        forgetFailureEpisode();
        if (report_.h <= options_.failed_threshold) setState(SensorState::Recovering);
      }
      break;
    case SensorState::Recovering:
      if (obs.invalid || h > options_.failed_threshold) {
        setState(SensorState::Failed);
      } else if (usable && h <= options_.degraded_threshold) {
        if (++report_.consecutive_good >= options_.recovery_frames) setState(SensorState::Healthy);
      } else {
        report_.consecutive_good = 0;
      }
      break;
  }
  report_.changed = report_.changed || was_changed;
  return true;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
