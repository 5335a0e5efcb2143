// Benchmark of the visual front-end at 640x480 stereo: median and p99 milliseconds per frame
// with the breakdown (rectify, quality, tracking, stereo matching, PnP + refinement), and the
// thread CPU time per frame (OpenCV limited to one thread) which does not depend on the load.
//
// Inputs: the real EuRoC V1_01 frames (centre-cropped from 752x480 to 640x480, raw with their
// distortion, so rectification is included) when ../shared/data is present, and a rendered
// moving sequence (synthetic, always). Usage: bench_visual [passes=5]; DFS_BENCH_STRAIGHT_EDGE=0
// in the environment turns the straight-edge weights off (the cost they add).
#include "dynamic_fusion_slam/core/visual/visual_odometry.h"

#include "core/euroc_loader.h"
#include "core/test_visual_synthetic.h"
#include "quantile.h"
#include "test_data.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <ctime>
#include <vector>

namespace v = dynamic_fusion_slam::core::visual;
namespace vs = dfs_test::visual_synth;
using dynamic_fusion_slam::core::Pose3;
using dynamic_fusion_slam::core::Vec3;

namespace {

struct Pair {
  double t;
  cv::Mat left, right;
};

struct Stats {
  std::vector<double> rectify, quality, tracking, stereo, motion, total, stereo_kf, cpu;
  int frames = 0, valid = 0, keyframes = 0;
  void add(const v::VisualOdometryResult& r, double cpu_ms) {
    cpu.push_back(cpu_ms);
    rectify.push_back(r.timing.rectify_ms);
    quality.push_back(r.timing.quality_ms);
    tracking.push_back(r.timing.tracking_ms);
    stereo.push_back(r.timing.stereo_ms);
    motion.push_back(r.timing.motion_ms);
    total.push_back(r.timing.total_ms);
    if (r.keyframe) stereo_kf.push_back(r.timing.stereo_ms);
    ++frames;
    valid += r.measurement.valid ? 1 : 0;
    keyframes += r.keyframe ? 1 : 0;
  }
};

/// CPU time of this thread [ms] (immune to other processes on a shared machine).
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

void print(const char* name, const Stats& s) {
  std::printf("\n%s: %d frames, %d valid, %d keyframes\n", name, s.frames, s.valid, s.keyframes);
  std::printf("  %-22s %8s %8s\n", "stage [ms]", "median", "p99");
  auto row = [](const char* n, const std::vector<double>& x) {
    std::printf("  %-22s %8.3f %8.3f\n", n, dfs_test::quantile(x, 0.5), dfs_test::quantile(x, 0.99));
  };
  row("rectify", s.rectify);
  row("quality", s.quality);
  row("tracking (KLT+detect)", s.tracking);
  row("stereo matching", s.stereo);
  row("  on keyframes only", s.stereo_kf);
  row("PnP + refinement", s.motion);
  row("total per frame", s.total);
  row("CPU time per frame", s.cpu);
}

Stats run(const v::StereoRig& rig, v::VisualOdometryOptions opt, const std::vector<Pair>& seq,
          int passes) {
  const char* edge = std::getenv("DFS_BENCH_STRAIGHT_EDGE");
  if (edge != nullptr && std::string(edge) == "0") opt.straight_edge.enabled = false;
  Stats s;
  for (int p = 0; p < passes; ++p) {
    v::VisualOdometry vo(opt);
    vo.setStereoRig(rig);
    for (const Pair& f : seq) {
      const double c0 = threadCpuMs();
      const v::VisualOdometryResult r = vo.processStereo(f.t, f.left, f.right);
      s.add(r, threadCpuMs() - c0);
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const int passes = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  // One thread, so that the thread CPU time is the whole cost of a frame.
  cv::setNumThreads(1);
  std::printf("bench_visual: 640x480 stereo, %d passes per sequence, OpenCV threads %d\n"
              "(stage figures are wall-clock; the last row is this thread's CPU time)\n",
              passes, cv::getNumThreads());

  // Real EuRoC, centre crop 640x480 of the raw images, calibration shifted accordingly.
  const std::string dir = dfs_test::dataPath("euroc_v1_01_micro");
  dfs_test::euroc::Dataset ds;
  std::string why;
  if (dfs_test::exists(dir) && dfs_test::euroc::load(dir, &ds, &why)) {
    const int x0 = (752 - 640) / 2;
    v::CameraCalibration c0 = ds.cam0.calib, c1 = ds.cam1.calib;
    c0.width = c1.width = 640;
    c0.K[2] -= x0;
    c1.K[2] -= x0;
    v::StereoRig rig;
    if (!rig.configureFromRaw(c0, c1, ds.cam1.T_BS.inverse() * ds.cam0.T_BS, &why)) {
      std::printf("rig: %s\n", why.c_str());
      return 1;
    }
    std::vector<Pair> seq;
    for (std::size_t i = 0; i < ds.cam0.frames.size() && i < ds.cam1.frames.size(); ++i) {
      Pair p;
      p.t = ds.cam0.frames[i].t;
      p.left = cv::imread(ds.cam0.frames[i].path, cv::IMREAD_GRAYSCALE)(cv::Rect(x0, 0, 640, 480))
                   .clone();
      p.right = cv::imread(ds.cam1.frames[i].path, cv::IMREAD_GRAYSCALE)(cv::Rect(x0, 0, 640, 480))
                    .clone();
      seq.push_back(p);
    }
    v::VisualOdometryOptions opt;
    opt.T_body_camera = ds.cam0.T_BS;
    print("EuRoC V1_01 (raw, rectified on the fly), keyframe mode", run(rig, opt, seq, passes));
    opt.frame_to_frame = true;
    print("EuRoC V1_01, frame-to-frame mode (stereo matching every frame)",
          run(rig, opt, seq, passes));
  } else {
    std::printf("EuRoC data not found at %s: real-data part skipped\n", dir.c_str());
  }

  // Synthetic moving sequence (rectified input).
  const vs::Room room;
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  std::vector<Pair> seq;
  for (int i = 0; i < 40; ++i) {
    const Pose3 T = vs::poseYaw(0.01 * i, Vec3(0.02 * i, 0.0, 0.04 * i));
    Pose3 T_lr = Pose3::Identity();
    T_lr.translation() = Vec3(0.12, 0, 0);
    seq.push_back({0.05 * i, vs::render(room, K, T), vs::render(room, K, T * T_lr)});
  }
  const v::StereoRig rig = vs::testRig(0.12);
  v::VisualOdometryOptions opt;
  print("synthetic room (moving 0.9 m/s, 11 deg/s), keyframe mode", run(rig, opt, seq, passes));
  opt.frame_to_frame = true;
  print("synthetic room, frame-to-frame mode", run(rig, opt, seq, passes));
  return 0;
}
