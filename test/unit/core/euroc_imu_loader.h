/**
 * @file euroc_imu_loader.h
 * @brief Test-side reader of EuRoC MAV CSV files: imu0/data.csv (`#timestamp [ns], w_RS_S_xyz
 * [rad/s], a_RS_S_xyz [m/s^2]`), the state ground truth gt0/data.csv (`#timestamp, p_RS_R_xyz
 * [m], q_RS_wxyz, v_RS_R_xyz [m/s], b_w_RS_S_xyz [rad/s], b_a_RS_S_xyz [m/s^2]`) and the T_BS
 * of a sensor.yaml. Header-only; for tests and benchmarks, not for the product.
 *
 * Stamps are converted to seconds relative to an origin in nanoseconds (keeps full precision:
 * 1.4e9 s as a double would only resolve ~0.2 us).
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace dfs_test {
namespace euroc {

using dynamic_fusion_slam::core::ImuSample;
using dynamic_fusion_slam::core::NavState;

/// One ground-truth row: the IMU (body) state.
struct GtState {
  std::int64_t stamp_ns = 0;
  NavState state;  ///< t relative to the origin; pose T_R_S (world R, sensor S)
};

/// Splits a CSV line into numbers; false on a parse error.
inline bool parseCsvNumbers(const std::string& line, std::vector<double>* values,
                            std::int64_t* first_as_int) {
  values->clear();
  std::stringstream ss(line);
  std::string cell;
  bool first = true;
  while (std::getline(ss, cell, ',')) {
    try {
      if (first) *first_as_int = std::stoll(cell);
      values->push_back(std::stod(cell));
    } catch (...) {
      return false;
    }
    first = false;
  }
  return true;
}

/// Loads imu0/data.csv; t = (stamp_ns - origin_ns) * 1e-9. False on error (why says it).
inline bool loadImuCsv(const std::string& file, std::int64_t origin_ns, std::vector<ImuSample>* out,
                       std::string* why) {
  std::ifstream in(file);
  if (!in) {
    *why = "cannot open " + file;
    return false;
  }
  out->clear();
  std::string line;
  std::vector<double> v;
  std::int64_t ns = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!parseCsvNumbers(line, &v, &ns) || v.size() < 7) {
      *why = "bad IMU line: " + line;
      return false;
    }
    ImuSample s;
    s.t = static_cast<double>(ns - origin_ns) * 1e-9;
    s.gyro = dynamic_fusion_slam::core::Vec3(v[1], v[2], v[3]);
    s.accel = dynamic_fusion_slam::core::Vec3(v[4], v[5], v[6]);
    out->push_back(s);
  }
  return !out->empty();
}

/// Loads gt0/data.csv (state ground truth). False on error.
inline bool loadGroundTruthCsv(const std::string& file, std::int64_t origin_ns,
                               std::vector<GtState>* out, std::string* why) {
  std::ifstream in(file);
  if (!in) {
    *why = "cannot open " + file;
    return false;
  }
  out->clear();
  std::string line;
  std::vector<double> v;
  std::int64_t ns = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!parseCsvNumbers(line, &v, &ns) || v.size() < 17) {
      *why = "bad ground-truth line: " + line;
      return false;
    }
    GtState g;
    g.stamp_ns = ns;
    g.state.t = static_cast<double>(ns - origin_ns) * 1e-9;
    g.state.pose.setIdentity();
    g.state.pose.translation() = dynamic_fusion_slam::core::Vec3(v[1], v[2], v[3]);
    g.state.pose.linear() = Eigen::Quaterniond(v[4], v[5], v[6], v[7]).normalized().toRotationMatrix();
    g.state.velocity = dynamic_fusion_slam::core::Vec3(v[8], v[9], v[10]);
    g.state.gyro_bias = dynamic_fusion_slam::core::Vec3(v[11], v[12], v[13]);
    g.state.accel_bias = dynamic_fusion_slam::core::Vec3(v[14], v[15], v[16]);
    out->push_back(g);
  }
  return !out->empty();
}

/// First stamp [ns] of a EuRoC CSV (the origin for the loaders); -1 on error.
inline std::int64_t firstStampNs(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    try {
      return std::stoll(line.substr(0, line.find(',')));
    } catch (...) {
      return -1;
    }
  }
  return -1;
}

/**
 * Reads the 16 numbers of `T_BS: data: [...]` from a sensor.yaml without a YAML parser (the
 * files start with an OpenCV "%YAML:1.0" directive). False when absent or malformed.
 */
inline bool loadTBS(const std::string& file, Eigen::Isometry3d* T_BS) {
  std::ifstream in(file);
  if (!in) return false;
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  const std::size_t key = text.find("T_BS");
  if (key == std::string::npos) return false;
  const std::size_t open = text.find('[', text.find("data", key));
  const std::size_t close = text.find(']', open);
  if (open == std::string::npos || close == std::string::npos) return false;
  std::stringstream nums(text.substr(open + 1, close - open - 1));
  std::vector<double> d;
  std::string cell;
  while (std::getline(nums, cell, ',')) {
    try {
      d.push_back(std::stod(cell));
    } catch (...) {
      return false;
    }
  }
  if (d.size() != 16) return false;
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = d[static_cast<std::size_t>(4 * r + c)];
  T_BS->matrix() = M;
  return true;
}

}  // namespace euroc
}  // namespace dfs_test
