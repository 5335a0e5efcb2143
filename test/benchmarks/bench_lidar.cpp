// Benchmark of the LiDAR front-end (not a test): median and p99 milliseconds per sweep for
// synthetic 16-ring (VLP-16-like) and 32-ring (HDL-32-like) sweeps of 1800 columns, with the
// breakdown, and the time of one scan-to-scan registration on the real KITTI HDL-64 scans.
// Times are CPU time of the bench thread (the machine is shared). To compare runs made under
// different load, every sweep is followed by a fixed reference workload (sorting and 3x3
// eigen solves, a few ms) timed the same way: "ratio" is front-end CPU / reference CPU
// (medians), which cancels a slower or busier core to first order. The load average is printed.
// The 16- and 32-ring runs are made twice back to back: coarse-to-fine registration on every
// sweep (the schedule before fine_start_with_guess) and the default.
// Usage: bench_lidar [sweeps=200]
#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"

#include <Eigen/Eigenvalues>

#include "core/test_lidar_synthetic.h"
#include "quantile.h"
#include "test_data.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::lidar;

namespace {

// CPU time of this thread [ms]: the machine is shared, wall time includes waiting for a core.
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/// The fixed reference workload: returns its CPU time [ms] (a checksum keeps it alive).
double referenceWorkload(double* sink) {
  const double c0 = threadCpuMs();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  std::vector<float> v(60000);
  for (auto& x : v) x = U(rng);
  std::sort(v.begin(), v.end());
  double acc = v[v.size() / 3];
  for (int k = 0; k < 3000; ++k) {
    Mat3 A;
    for (int i = 0; i < 9; ++i) A.data()[i] = U(rng);
    Eigen::SelfAdjointEigenSolver<Mat3> es;
    es.computeDirect(A * A.transpose());
    acc += es.eigenvalues()(0);
  }
  *sink += acc;
  return threadCpuMs() - c0;
}

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct Stats {
  double median = 0, p99 = 0, max = 0;
};

Stats stats(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  s.median = dfs_test::quantile(v, 0.5);
  s.p99 = dfs_test::quantile(v, 0.99);
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

void runSynthetic(int rings, double fov_min, double fov_max, int sweeps, bool fine_start) {
  const auto world = dfs_test::roomWorld();
  dfs_test::SensorModel s;
  s.rings = rings;
  s.fov_min_deg = fov_min;
  s.fov_max_deg = fov_max;
  s.columns = 1800;
  s.noise = 0.01;
  LidarOdometryOptions o;
  o.preprocess.num_rings = rings;
  o.preprocess.vertical_fov_min_deg = fov_min;
  o.preprocess.vertical_fov_max_deg = fov_max;
  o.fine_start_with_guess = fine_start;
  if (const char* e = std::getenv("BENCH_PLANES")) o.features.max_planes_per_sector = std::atoi(e);
  if (const char* e = std::getenv("BENCH_EDGES")) o.features.max_edges_per_sector = std::atoi(e);
  LidarOdometry odo(o);
  // Back and forth along the room at 1 m/s with a 0.3 rad/s yaw oscillation.
  auto truth = [](double t) {
    return dfs_test::makePose(-4.0 + 4.0 * std::sin(0.25 * t), -1.0 + 0.5 * std::sin(0.1 * t), 0.0,
                              0.4 * std::sin(0.3 * t));
  };
  std::vector<double> pre, desk, feat, reg, search, solve, map, total, cpu, ref;
  int valid = 0, iterations = 0, searches = 0;
  double sink = 0.0;
  Pose3 first = Pose3::Identity();
  double sq = 0;
  for (int k = 0; k < sweeps; ++k) {
    const double t0 = 0.1 * k;
    s.seed = 100 + k;
    const LidarSweep sw = dfs_test::simulateSweep(world, s, [&](double tau) { return truth(t0 + tau); }, t0);
    const double c0 = threadCpuMs();
    const LidarResult r = odo.process(sw);
    const double c1 = threadCpuMs();
    ref.push_back(referenceWorkload(&sink));
    const double t_end = t0 + 0.1 * 1799 / 1800;
    if (k == 0) {
      first = truth(t_end);
      continue;
    }
    if (!r.valid) {
      std::printf("  sweep %d invalid: %s\n", k, r.reason.c_str());
      continue;
    }
    ++valid;
    iterations += r.registration.iterations;
    searches += r.registration.searches;
    const Pose3 expect = first.inverse() * truth(t_end);
    sq += (expect.inverse() * r.pose_odom).translation().squaredNorm();
    pre.push_back(r.timing.preprocess_ms);
    desk.push_back(r.timing.deskew_ms);
    feat.push_back(r.timing.features_ms);
    reg.push_back(r.timing.registration_ms);
    search.push_back(r.registration.search_ms);
    solve.push_back(r.registration.solve_ms);
    map.push_back(r.timing.map_ms);
    total.push_back(r.timing.total_ms);
    cpu.push_back(c1 - c0);
  }
  auto line = [](const char* name, const std::vector<double>& v) {
    const Stats st = stats(v);
    std::printf("  %-14s median %7.2f ms  p99 %7.2f ms  max %7.2f ms\n", name, st.median, st.p99, st.max);
  };
  std::printf("%d rings x 1800 columns (%d points/sweep), %s, %d sweeps, %d valid, position RMSE %.3f m (unaligned)\n",
              rings, rings * 1800,
              fine_start ? "fine start with a motion guess (default)" : "coarse-to-fine every sweep (before)", sweeps,
              valid, std::sqrt(sq / std::max(1, valid)));
  line("preprocess", pre);
  line("deskew", desk);
  line("features", feat);
  line("registration", reg);
  line(" - search", search);
  line(" - solve", solve);
  line("map update", map);
  line("TOTAL/sweep", total);
  line("CPU/sweep", cpu);
  line("reference", ref);
  std::printf("  ratio CPU/sweep : reference = %.3f (medians); load average %s\n",
              stats(cpu).median / std::max(1e-9, stats(ref).median), loadAverage().c_str());
  std::printf("  %.2f outer iterations (%.2f correspondence searches) per registration on average\n",
              double(iterations) / std::max(1, valid), double(searches) / std::max(1, valid));
  if (sink == 42.0) std::printf(" \n");
}

void runKitti() {
  if (!dfs_test::exists(dfs_test::dataPath("kitti_hdl64_scans"))) {
    std::printf("KITTI: data not found at %s, skipped\n", dfs_test::dataPath("kitti_hdl64_scans").c_str());
    return;
  }
  std::vector<LidarSweep> sw(6);
  for (int i = 0; i < 6; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "kitti_hdl64_scans/%06d.bin", i);
    if (!dfs_test::readKittiBin(dfs_test::dataPath(name), &sw[i], 0.1 * i)) return;
  }
  LidarOdometryOptions o;
  o.preprocess.num_rings = 64;
  o.preprocess.vertical_fov_min_deg = -24.8;
  o.preprocess.vertical_fov_max_deg = 2.0;
  o.preprocess.min_range = 3.0;
  o.preprocess.max_range = 80.0;
  o.features.max_planes_per_sector = 6;
  o.features.max_edges_per_sector = 2;
  o.registration.max_iterations = 12;
  o.registration.initial_correspondence_distance = 5.0;
  o.registration.initial_point_to_plane = 3.0;
  std::vector<double> times;
  for (int rep = 0; rep < 3; ++rep) {
    for (int i = 0; i + 1 < 6; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const RegistrationResult r = registerSweeps(sw[i + 1], sw[i], Pose3::Identity(), o);
      times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (rep == 0) {
        std::printf("  KITTI %d->%d: ok %d |t| %.3f m, %d+%d correspondences, %d iterations, %.1f ms\n", i + 1, i,
                    r.ok, r.T_target_source.translation().norm(), r.edge_correspondences,
                    r.plane_correspondences, r.iterations, times.back());
      }
    }
  }
  const Stats st = stats(times);
  std::printf("KITTI HDL-64 (~120k points/scan) scan-to-scan registration incl. preprocessing and features of both "
              "scans, from identity: median %.1f ms, p99 %.1f ms (%zu runs)\n",
              st.median, st.p99, times.size());
}

}  // namespace

int main(int argc, char** argv) {
  const int sweeps = argc > 1 ? std::max(10, std::atoi(argv[1])) : 200;
  // Both registration schedules back to back under the same load: the coarse-to-fine
  // schedule on every sweep (LidarOdometryOptions::fine_start_with_guess = false, as before)
  // and the default fine start whenever a motion guess exists.
  for (const bool fine : {false, true}) runSynthetic(16, -15.0, 15.0, sweeps, fine);
  for (const bool fine : {false, true}) runSynthetic(32, -30.67, 10.67, sweeps, fine);
  runKitti();
  return 0;
}
