/**
 * @file euroc_loader.h
 * @brief Test-side reader of the EuRoC MAV folder layout (camN/data.csv and the png files under camN/data,
 * camN/sensor.yaml with intrinsics, radial-tangential distortion and T_BS) and of a TUM
 * ground-truth file. Header-only; for tests and benchmarks, not for the product.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"
#include "dynamic_fusion_slam/core/visual/camera_model.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace dfs_test {
namespace euroc {

using dynamic_fusion_slam::core::Pose3;
using dynamic_fusion_slam::core::StampedPose;
using dynamic_fusion_slam::core::Trajectory;

/// One image of a camera stream.
struct Frame {
  std::int64_t stamp_ns = 0;
  double t = 0.0;         ///< [s]
  std::string path;       ///< absolute path of the png
};

/// One camera: calibration (raw, distorted), extrinsic and its frames.
struct Camera {
  dynamic_fusion_slam::core::visual::CameraCalibration calib;
  Pose3 T_BS = Pose3::Identity();  ///< sensor -> body
  std::vector<Frame> frames;
};

/// Loads a sensor.yaml (the OpenCV "%YAML:1.0" directive line is skipped). False on error.
inline bool loadSensorYaml(const std::string& file, Camera* cam, std::string* why) {
  std::ifstream in(file);
  if (!in) {
    *why = "cannot open " + file;
    return false;
  }
  std::stringstream body;
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("%YAML", 0) != 0) body << line << "\n";
  try {
    const YAML::Node n = YAML::Load(body.str());
    const std::vector<double> T = n["T_BS"]["data"].as<std::vector<double>>();
    const std::vector<int> res = n["resolution"].as<std::vector<int>>();
    const std::vector<double> k = n["intrinsics"].as<std::vector<double>>();
    const std::vector<double> d = n["distortion_coefficients"].as<std::vector<double>>();
    if (T.size() != 16 || res.size() != 2 || k.size() != 4) {
      *why = "unexpected sizes in " + file;
      return false;
    }
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) cam->T_BS.matrix()(r, c) = T[4 * r + c];
    cam->calib = dynamic_fusion_slam::core::visual::makeCalibration(res[0], res[1], k[0], k[1],
                                                                     k[2], k[3], d);
  } catch (const std::exception& e) {
    *why = std::string("yaml: ") + e.what();
    return false;
  }
  return true;
}

/// Loads camN/data.csv (#timestamp [ns],filename).
inline bool loadFrames(const std::string& cam_dir, Camera* cam, std::string* why) {
  std::ifstream in(cam_dir + "/data.csv");
  if (!in) {
    *why = "cannot open " + cam_dir + "/data.csv";
    return false;
  }
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t comma = line.find(',');
    if (comma == std::string::npos) continue;
    Frame f;
    f.stamp_ns = std::stoll(line.substr(0, comma));
    f.t = static_cast<double>(f.stamp_ns) * 1e-9;
    std::string name = line.substr(comma + 1);
    while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
    f.path = cam_dir + "/data/" + name;
    cam->frames.push_back(f);
  }
  return !cam->frames.empty();
}

/// Reads a TUM trajectory file (t tx ty tz qx qy qz qw).
inline Trajectory loadTum(const std::string& file) {
  Trajectory traj;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(is >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) continue;
    StampedPose p;
    p.t = t;
    p.pose = Pose3::Identity();
    p.pose.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(x, y, z);
    traj.push_back(p);
  }
  return traj;
}

/// Pose at time t, linear in translation and slerp in rotation; false outside the range.
inline bool interpolate(const Trajectory& traj, double t, Pose3* out) {
  if (traj.size() < 2 || t < traj.front().t || t > traj.back().t) return false;
  const auto it = std::lower_bound(traj.begin(), traj.end(), t,
                                   [](const StampedPose& p, double v) { return p.t < v; });
  if (it == traj.begin()) {
    *out = it->pose;
    return true;
  }
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double s = (b.t - a.t) > 0 ? (t - a.t) / (b.t - a.t) : 0.0;
  const Eigen::Quaterniond qa(a.pose.linear()), qb(b.pose.linear());
  *out = Pose3::Identity();
  out->linear() = qa.slerp(s, qb).toRotationMatrix();
  out->translation() = (1 - s) * a.pose.translation() + s * b.pose.translation();
  return true;
}

/// The whole dataset folder.
struct Dataset {
  Camera cam0, cam1;
  Trajectory groundtruth;  ///< T_world_body
};

inline bool load(const std::string& root, Dataset* ds, std::string* why) {
  if (!loadSensorYaml(root + "/cam0/sensor.yaml", &ds->cam0, why)) return false;
  if (!loadSensorYaml(root + "/cam1/sensor.yaml", &ds->cam1, why)) return false;
  if (!loadFrames(root + "/cam0", &ds->cam0, why)) return false;
  if (!loadFrames(root + "/cam1", &ds->cam1, why)) return false;
  ds->groundtruth = loadTum(root + "/groundtruth_tum.txt");
  return true;
}

}  // namespace euroc
}  // namespace dfs_test
