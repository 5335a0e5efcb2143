// Shared by the stereo front-end's simulator tests: a scenario of the repository with the
// stereo camera only (LiDAR and wheels off) and without its faults, and the rig's camera as
// the visual front-end's intrinsics.
#pragma once

#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/sim_types.h"
#include "dynamic_fusion_slam/core/visual/camera_model.h"

#include <string>

namespace dynamic_fusion_slam {
namespace test {

/// scenarios/<name>.yaml for @p duration seconds: stereo camera, no LiDAR, no wheels, no faults.
inline core::sim::ScenarioOptions stereoOnlyScenario(const std::string& name, double duration) {
  core::sim::ScenarioOptions so =
      core::sim::loadScenario(std::string(DFS_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
  so.duration = duration;
  so.camera.mode = core::sim::CameraMode::Stereo;
  so.lidar.enabled = false;
  so.wheel.enabled = false;
  so.faults.clear();
  return so;
}

/// The simulated camera's intrinsics as the front-end's (no distortion).
inline core::visual::PinholeIntrinsics pinholeOf(const core::sim::CameraIntrinsics& c) {
  core::visual::PinholeIntrinsics K;
  K.fx = c.fx;
  K.fy = c.fy;
  K.cx = c.cx;
  K.cy = c.cy;
  K.width = c.width;
  K.height = c.height;
  return K;
}

}  // namespace test
}  // namespace dynamic_fusion_slam
