/**
 * @file input_log.h
 * @brief A recorded estimator input stream (IMU samples and front-end measurements in arrival
 * order) with its ground truth, saved to and loaded from a text file, so that estimator
 * experiments and benchmarks can be repeated without re-running the simulator and the
 * front-ends (minutes per scenario).
 *
 * Format: one record per line, numbers at full double precision, fields separated by spaces;
 * the first line is "dfs_input_log 1". Records: "I" IMU sample, "M" measurement (sensor id,
 * kind, stamps, flags, pose as p + q(xyzw), the 36 covariance entries row-major, then every
 * QualityFigures field in declaration order; logs from before saturated_share was added end one
 * field earlier and read back with it at -1), "T" ground-truth pose, "S" ground-truth navigation state.
 */
#pragma once

#include "dynamic_fusion_slam/core/pipeline/sim_stream.h"

#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

/// What a log holds.
struct InputLog {
  std::vector<RecordedInput> inputs;
  Trajectory ground_truth;
  std::vector<NavState> ground_truth_states;
};

/// Writes @p log to @p path; false (and @p error, when given) if the file cannot be written.
bool saveInputLog(const std::string& path, const InputLog& log, std::string* error = nullptr);

/**
 * Reads @p path into @p log (replacing its content). False, with the line that failed in
 * @p error, on a missing file, a wrong header or a malformed or non-finite record.
 */
bool loadInputLog(const std::string& path, InputLog* log, std::string* error = nullptr);

}  // namespace core
}  // namespace dynamic_fusion_slam
