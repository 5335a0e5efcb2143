// Simulator speed: ms per LiDAR sweep and per stereo frame (median, p99), and optionally the
// wall and CPU time of a whole scenario run into a sink that drops everything (the CPU time,
// all threads, is the figure that stays comparable on a loaded machine).
//   bench_simulator [scenario.yaml] [--frames N] [--full]
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include "quantile.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core::sim;

namespace {

double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

/// CPU time of the process so far (user + system, all threads) [s].
double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void report(const char* what, const std::vector<double>& ms) {
  if (ms.empty()) return;
  const double median = dfs_test::quantile(ms, 0.5);
  const double p99 = dfs_test::quantile(ms, 0.99);
  std::printf("%-22s n=%3zu  median %7.2f ms  p99 %7.2f ms\n", what, ms.size(), median, p99);
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = std::string(DFS_SOURCE_DIR) + "/scenarios/indoor_hall.yaml";
  int frames = 40;
  bool full = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) frames = std::max(1, std::atoi(argv[++i]));
    else if (a == "--full") full = true;
    else path = a;
  }
  const ScenarioOptions s = loadScenario(path);
  auto t_build = std::chrono::steady_clock::now();
  Simulator sim(s);
  std::printf("scenario %s: %s, %zu primitives, world build %.1f ms\n", s.name.c_str(),
              sim.world().description().c_str(), sim.world().primitives().size(), msSince(t_build));
  std::printf("lidar %d rings x %d columns, camera %dx%d %s, %d render threads\n", s.lidar.rings, s.lidar.columns,
              s.camera.width, s.camera.height, s.camera.mode == CameraMode::Stereo ? "stereo" : "rgbd",
              s.camera.threads);
  std::vector<double> lidar_ms, stereo_ms, rgbd_ms;
  for (int k = 0; k < frames; ++k) {
    const double t = k * s.duration / frames;
    auto a = std::chrono::steady_clock::now();
    const LidarScan scan = sim.lidarScan(t);
    lidar_ms.push_back(msSince(a));
    a = std::chrono::steady_clock::now();
    const StereoFrame f = sim.stereoFrame(t);
    stereo_ms.push_back(msSince(a));
    if (scan.points.empty() || f.left.empty()) std::printf("warning: empty output at t=%.2f\n", t);
  }
  report("lidar sweep", lidar_ms);
  report("stereo frame (L+R)", stereo_ms);
  if (full) {
    SimSink drop;
    auto a = std::chrono::steady_clock::now();
    const double cpu0 = cpuSeconds();
    Simulator run_sim(s);
    const SimStats st = run_sim.run(drop);
    const double wall = msSince(a) / 1000.0, cpu = cpuSeconds() - cpu0;
    std::printf("full run: %.1f s simulated in %.1f s wall, %.1f s CPU (%.2f cores busy; lidar %.1f s, camera "
                "%.1f s wall); %zu imu, %zu lidar, %zu stereo, %zu rgbd, %zu wheel\n",
                s.duration, wall, cpu, cpu / wall, st.lidar_seconds, st.camera_seconds, st.imu, st.lidar, st.stereo,
                st.rgbd, st.wheel);
  }
  return 0;
}
