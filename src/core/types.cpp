#include "dynamic_fusion_slam/core/types.h"

namespace dynamic_fusion_slam {
namespace core {

const char* sensorKindName(SensorKind kind) {
  switch (kind) {
    case SensorKind::Imu: return "imu";
    case SensorKind::Lidar: return "lidar";
    case SensorKind::Stereo: return "stereo";
    case SensorKind::Rgbd: return "rgbd";
    case SensorKind::Odometry: return "odometry";
  }
  return "unknown";
}

}  // namespace core
}  // namespace dynamic_fusion_slam
