#include "dynamic_fusion_slam/core/fusion/estimator.h"

#include <sstream>

namespace dynamic_fusion_slam {
namespace core {

const char* sensorStateName(SensorState s) {
  switch (s) {
    case SensorState::Healthy: return "healthy";
    case SensorState::Degraded: return "degraded";
    case SensorState::Failed: return "failed";
    case SensorState::Recovering: return "recovering";
  }
  return "unknown";
}

SensorStatus& statusEntry(FusionStatus& status, const std::string& id, SensorKind kind) {
  for (auto& s : status.sensors) {
    if (s.sensor_id == id) return s;
  }
  SensorStatus s;
  s.sensor_id = id;
  s.kind = kind;
  status.sensors.push_back(s);
  return status.sensors.back();
}

const char* fusionModeName(FusionMode m) {
  switch (m) {
    case FusionMode::Normal: return "normal";
    case FusionMode::Degraded: return "degraded";
    case FusionMode::Conservative: return "conservative";
  }
  return "unknown";
}

std::string statusAlerts(const FusionStatus& status) {
  std::ostringstream out;
  const char* sep = "";
  for (const SensorStatus& s : status.sensors) {
    if (s.state == SensorState::Degraded || s.state == SensorState::Failed) {
      out << sep << s.sensor_id << " " << sensorStateName(s.state);
      sep = "; ";
    }
  }
  if (status.mode == FusionMode::Conservative) out << sep << "conservative propagation";
  return out.str();
}

}  // namespace core
}  // namespace dynamic_fusion_slam
