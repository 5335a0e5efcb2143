// Benchmark of the IMU building blocks (not a test): median and p99 microseconds (thread CPU
// time) for preintegrating a 0.1 s window (20 intervals at 200 Hz), for one unscented
// propagation of the 15-dim navigation state over that window (31 sigma points through
// strapdownStep), for the linearised covariance propagation, and per sample of the IMU filter.
// Usage: bench_imu [repetitions=2000]
#include "dynamic_fusion_slam/core/imu/imu_filter.h"
#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/imu/unscented_transform.h"

#include "quantile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <vector>

using namespace dynamic_fusion_slam::core;

namespace {

double threadCpuUs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

void report(const char* what, const std::vector<double>& v) {
  const double median = dfs_test::quantile(v, 0.5);
  const double p99 = dfs_test::quantile(v, 0.99);
  std::printf("%-48s median %9.2f us   p99 %9.2f us   (n=%zu)\n", what, median, p99, v.size());
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(10, std::atoi(argv[1])) : 2000;
  std::mt19937 rng(1);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<ImuSample> window;
  for (int k = 0; k <= 20; ++k) {
    ImuSample s;
    s.t = k * 0.005;
    s.gyro = Vec3(0.3, -0.1, 0.5) + 0.01 * Vec3(n01(rng), n01(rng), n01(rng));
    s.accel = Vec3(0.5, 0.1, kGravity) + 0.05 * Vec3(n01(rng), n01(rng), n01(rng));
    window.push_back(s);
  }
  NavState x;
  x.gyro_bias = Vec3(0.001, 0.002, -0.001);
  x.accel_bias = Vec3(0.01, 0.02, 0.03);
  Vec15 sd;
  sd << 0.02, 0.02, 0.02, 0.01, 0.01, 0.02, 0.05, 0.05, 0.05, 1e-3, 1e-3, 1e-3, 0.02, 0.02, 0.02;
  const Mat15 P = sd.cwiseAbs2().asDiagonal();
  const PreintegrationOptions noise;

  std::vector<double> t_pre, t_ut, t_lin, t_filter;
  double sink = 0.0;
  for (int r = 0; r < reps; ++r) {
    double t0 = threadCpuUs();
    ImuPreintegration pre(noise, x.gyro_bias, x.accel_bias);
    for (std::size_t k = 1; k < window.size(); ++k) pre.integrateSamples(window[k - 1], window[k]);
    t_pre.push_back(threadCpuUs() - t0);
    sink += pre.deltaP().x();

    t0 = threadCpuUs();
    const Mat15 lin = pre.propagateCovariance(x, P);
    t_lin.push_back(threadCpuUs() - t0);
    sink += lin(0, 0);

    t0 = threadCpuUs();
    const NavUtResult ut = unscentedPropagateNavState(x, P, window, noise);
    t_ut.push_back(threadCpuUs() - t0);
    sink += ut.cov(0, 0);
  }
  ImuFilter filter;
  for (int r = 0; r < reps * 10; ++r) {
    ImuSample s = window[static_cast<std::size_t>(r % 20)];
    s.t = r * 0.005;
    const double t0 = threadCpuUs();
    const ImuFilterResult fr = filter.process(s);
    t_filter.push_back(threadCpuUs() - t0);
    sink += fr.sample.gyro.x();
  }
  std::printf("bench_imu (thread CPU time; %d repetitions)\n", reps);
  report("preintegration, 0.1 s window (20 x 5 ms)", t_pre);
  report("linearised 15x15 covariance propagation", t_lin);
  report("UT propagation 15-dim state, 0.1 s (31 sigma)", t_ut);
  report("IMU filter, per sample (window 15)", t_filter);
  std::printf("(checksum %.3f)\n", sink);
  return 0;
}
