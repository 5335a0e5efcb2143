/**
 * @file tum_io.h
 * @brief Reading and writing trajectories in the TUM RGB-D text format.
 *
 * One pose a line: `t tx ty tz qx qy qz qw` (stamp [s], position [m] of the body in the
 * trajectory's world frame, unit quaternion of the body orientation, Hamilton, w last).
 * The pose is T_world_body. `#` starts a comment (whole line or trailing); blank lines are
 * ignored; commas are accepted as separators. Malformed lines (wrong field count, text that
 * is not a number, a quaternion whose norm is off by more than a tolerance) and lines with
 * NaN/Inf are skipped and counted, never fatal on their own.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

/// Options of readTum().
struct TumReadOptions {
  /// |norm(q) - 1| above this marks a line malformed (the quaternion is normalised otherwise).
  double quaternion_norm_tolerance = 0.01;
  /// Stamps not strictly increasing: false = the read fails; true = sort (stable) and drop
  /// exact duplicate stamps (counted in `duplicates_dropped`).
  bool sort_if_unsorted = false;
  /// Number of problem lines quoted in `problems` (the counts are always complete).
  std::size_t max_reported_problems = 5;

  /// Empty when the options are usable, otherwise what is wrong.
  std::string validate() const;
};

/// Outcome of readTum().
struct TumReadResult {
  bool ok = false;                 ///< false: `error` says why; `trajectory` may be partial
  std::string error;
  Trajectory trajectory;           ///< poses of the accepted lines, increasing stamps when ok
  std::size_t lines_total = 0;     ///< physical lines in the input
  std::size_t skipped_malformed = 0;
  std::size_t skipped_nonfinite = 0;
  bool sorted = true;              ///< stamps were strictly increasing in the input
  std::size_t duplicates_dropped = 0;
  std::vector<std::string> problems;  ///< "line N: reason" for the first problem lines
};

/// Parse TUM text from a stream. An input with no valid pose is an error ("no poses").
TumReadResult readTum(std::istream& in, const TumReadOptions& options = TumReadOptions());

/// Parse a TUM file. A file that cannot be opened is an error naming the path.
TumReadResult readTumFile(const std::string& path, const TumReadOptions& options = TumReadOptions());

/**
 * Write a trajectory as TUM text, each number with the shortest representation that reads
 * back to the same double (so stamps like 1403715273.26214 keep all their digits).
 * @param header optional comment written as the first line (prefixed with "# ").
 */
void writeTum(std::ostream& out, const Trajectory& trajectory, const std::string& header = "");

/// Write a TUM file; returns false (and sets `error`) when the file cannot be written.
bool writeTumFile(const std::string& path, const Trajectory& trajectory, std::string* error,
                  const std::string& header = "");

/// Classification of one text line by parseNumberLine().
enum class LineKind { Blank, Numbers, Malformed, NonFinite };

/**
 * Split a line into numbers (whitespace or commas; `#` starts a comment). Blank/comment-only
 * lines give Blank; a token that is not a number gives Malformed (with `reason`); a NaN or
 * Inf token gives NonFinite. Shared by the trajectory and covariance readers.
 */
LineKind parseNumberLine(const std::string& line, std::vector<double>* values, std::string* reason);

/// Shortest decimal text of `value` that parses back to exactly `value` ("nan"/"inf" as such).
std::string formatRoundTrip(double value);

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
