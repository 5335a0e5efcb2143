// Benchmark of the maps (not a test): thread-CPU milliseconds per inserted sweep (median,
// p99) of core::mapping::Mapper on the simulated indoor_hall's 16-ring, 1800-column LiDAR
// sweeps placed with the exact ground truth, split into OctoMap / point map / grid, for the
// launch defaults (OctoMap 0.15 m, 30 m range, batch_insertion) against the in-process
// baseline octomap::OcTree::insertPointCloud (batch_insertion false, with and without
// lazy_eval), and a finer 0.10 m OctoMap both ways; plus the map sizes and the CPU ratio.
// Usage: bench_mapping [sweeps=40] [old|new: only the 0.15 m insertPointCloud or batch row,
// e.g. for perf record]
#include "dynamic_fusion_slam/core/mapping/mapper.h"
#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"

#include "quantile.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <vector>

using namespace dynamic_fusion_slam::core;

namespace {

double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Figures {
  double median = 0.0, p99 = 0.0;
};

Figures report(const char* name, const std::vector<double>& v) {
  Figures f;
  f.median = dfs_test::quantile(v, 0.5);
  f.p99 = dfs_test::quantile(v, 0.99);
  std::printf("  %-10s median %7.1f ms  p99 %7.1f ms\n", name, f.median, f.p99);
  return f;
}

/// OctoMap figures of one configuration.
Figures run(double resolution, bool batch, bool lazy, int sweeps) {
  sim::ScenarioOptions sc = sim::loadScenario(DFS_SOURCE_DIR "/scenarios/indoor_hall.yaml");
  sc.duration = 0.1 * sweeps + 1.0;
  sim::Simulator simulator(sc);
  mapping::MapperOptions mo;
  mo.insert_every_n = 1;
  mo.octomap.resolution = resolution;
  mo.octomap.batch_insertion = batch;
  mo.octomap.lazy_eval = lazy;
  mapping::OctomapBuilder octo(mo.octomap);
  mapping::PointMap points(mo.points);
  mapping::OccupancyGrid2D grid(mo.grid);
  std::vector<double> t_oct, t_pts, t_grid, t_all;
  std::size_t n_points = 0;
  for (int i = 0; i < sweeps; ++i) {
    const double t0 = 0.1 * i;
    const sim::LidarScan s = simulator.lidarScan(t0);
    std::vector<Eigen::Vector3f> p;
    std::vector<float> times;
    for (const auto& q : s.points) {
      p.emplace_back(q.x, q.y, q.z);
      times.push_back(q.time);
    }
    n_points += p.size();
    const Pose3 T0 = simulator.groundTruth(s.stamp).pose * simulator.rig().T_base_lidar;
    const Pose3 T1 = simulator.groundTruth(s.stamp + s.sweep_duration).pose * simulator.rig().T_base_lidar;
    const double c0 = threadCpuMs();
    const mapping::MapScan scan = mapping::makeDeskewedMapScan(p, times, T0, T1, s.sweep_duration);
    const double c1 = threadCpuMs();
    octo.insert(scan);
    const double c2 = threadCpuMs();
    points.insert(scan);
    const double c3 = threadCpuMs();
    grid.insert(scan);
    const double c4 = threadCpuMs();
    t_oct.push_back(c2 - c1);
    t_pts.push_back(c3 - c2);
    t_grid.push_back(c4 - c3);
    t_all.push_back(c4 - c0);
  }
  std::printf("OctoMap %.2f m %s, %d sweeps of %.0f points (indoor_hall, ground-truth poses):\n", resolution,
              batch ? "batch_insertion" : (lazy ? "insertPointCloud lazy_eval (old)" : "insertPointCloud (old)"),
              sweeps, static_cast<double>(n_points) / sweeps);
  const Figures f = report("octomap", t_oct);
  report("points", t_pts);
  report("grid", t_grid);
  report("total", t_all);
  std::printf("  maps: %zu occupied voxels, %zu leaves, %.1f MB; %zu map points; grid %dx%d\n",
              octo.occupiedCount(), octo.leafCount(), octo.memoryBytes() / 1e6, points.size(), grid.toArray().width,
              grid.toArray().height);
  return f;
}

void ratio(const char* what, const Figures& old_f, const Figures& new_f) {
  std::printf("%s: octomap CPU old/new median %.2fx, p99 %.2fx\n\n", what, old_f.median / new_f.median,
              old_f.p99 / new_f.p99);
}

}  // namespace

int main(int argc, char** argv) {
  const int sweeps = argc > 1 ? std::max(5, std::atoi(argv[1])) : 40;
  if (argc > 2) {
    run(0.15, std::strcmp(argv[2], "new") == 0, false, sweeps);
    return 0;
  }
  const Figures old15 = run(0.15, false, false, sweeps);
  run(0.15, false, true, sweeps);
  const Figures new15 = run(0.15, true, false, sweeps);
  ratio("0.15 m (launch default)", old15, new15);
  const Figures old10 = run(0.10, false, false, sweeps);
  const Figures new10 = run(0.10, true, false, sweeps);
  ratio("0.10 m", old10, new10);
  return 0;
}
