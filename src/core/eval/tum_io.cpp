#include "dynamic_fusion_slam/core/eval/tum_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

std::string TumReadOptions::validate() const {
  if (!(quaternion_norm_tolerance > 0.0) || !std::isfinite(quaternion_norm_tolerance)) {
    return "quaternion_norm_tolerance must be a positive finite number";
  }
  return "";
}

LineKind parseNumberLine(const std::string& line, std::vector<double>* values,
                         std::string* reason) {
  values->clear();
  std::string text = line.substr(0, line.find('#'));
  std::replace(text.begin(), text.end(), ',', ' ');
  std::istringstream tokens(text);
  std::string token;
  bool nonfinite = false;
  while (tokens >> token) {
    const char* begin = token.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(begin, &end);
    if (end == begin || *end != '\0') {
      if (reason != nullptr) *reason = "not a number: '" + token + "'";
      return LineKind::Malformed;
    }
    if (!std::isfinite(v)) nonfinite = true;
    values->push_back(v);
  }
  if (values->empty()) return LineKind::Blank;
  if (nonfinite) {
    if (reason != nullptr) *reason = "NaN or Inf value";
    return LineKind::NonFinite;
  }
  return LineKind::Numbers;
}

namespace {

void noteProblem(TumReadResult* r, std::size_t max_reported, std::size_t line_no,
                 const std::string& why) {
  if (r->problems.size() < max_reported) {
    r->problems.push_back("line " + std::to_string(line_no) + ": " + why);
  }
}

}  // namespace

TumReadResult readTum(std::istream& in, const TumReadOptions& options) {
  TumReadResult r;
  const std::string bad = options.validate();
  if (!bad.empty()) {
    r.error = "invalid TUM read options: " + bad;
    return r;
  }
  std::string line;
  std::vector<double> v;
  std::string reason;
  while (std::getline(in, line)) {
    ++r.lines_total;
    const LineKind kind = parseNumberLine(line, &v, &reason);
    if (kind == LineKind::Blank) continue;
    if (kind == LineKind::NonFinite) {
      ++r.skipped_nonfinite;
      noteProblem(&r, options.max_reported_problems, r.lines_total, reason);
      continue;
    }
    if (kind == LineKind::Malformed) {
      ++r.skipped_malformed;
      noteProblem(&r, options.max_reported_problems, r.lines_total, reason);
      continue;
    }
    if (v.size() != 8) {
      ++r.skipped_malformed;
      noteProblem(&r, options.max_reported_problems, r.lines_total,
                  "expected 8 numbers (t tx ty tz qx qy qz qw), got " + std::to_string(v.size()));
      continue;
    }
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double n = q.norm();
    if (std::abs(n - 1.0) > options.quaternion_norm_tolerance) {
      ++r.skipped_malformed;
      noteProblem(&r, options.max_reported_problems, r.lines_total,
                  "quaternion norm " + formatRoundTrip(n) + " is not 1");
      continue;
    }
    q.coeffs() /= n;
    StampedPose sp;
    sp.t = v[0];
    sp.pose = Pose3::Identity();
    sp.pose.linear() = q.toRotationMatrix();
    sp.pose.translation() = Vec3(v[1], v[2], v[3]);
    r.trajectory.push_back(sp);
  }
  for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
    if (!(r.trajectory[i].t > r.trajectory[i - 1].t)) {
      r.sorted = false;
      break;
    }
  }
  if (r.trajectory.empty()) {
    r.error = "no poses (" + std::to_string(r.lines_total) + " lines, " +
              std::to_string(r.skipped_malformed) + " malformed, " +
              std::to_string(r.skipped_nonfinite) + " non-finite)";
    return r;
  }
  if (!r.sorted) {
    if (!options.sort_if_unsorted) {
      r.error = "stamps are not strictly increasing (enable sorting to accept)";
      return r;
    }
    std::stable_sort(r.trajectory.begin(), r.trajectory.end(),
                     [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
    Trajectory unique;
    unique.reserve(r.trajectory.size());
    for (const StampedPose& p : r.trajectory) {
      if (!unique.empty() && p.t == unique.back().t) {
        ++r.duplicates_dropped;
        continue;
      }
      unique.push_back(p);
    }
    r.trajectory.swap(unique);
  }
  r.ok = true;
  return r;
}

TumReadResult readTumFile(const std::string& path, const TumReadOptions& options) {
  std::ifstream in(path);
  if (!in) {
    TumReadResult r;
    r.error = "cannot open '" + path + "'";
    return r;
  }
  TumReadResult r = readTum(in, options);
  if (!r.ok) r.error = path + ": " + r.error;
  return r;
}

std::string formatRoundTrip(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  // Start at the number of integer digits so that e.g. 50 prints as "50", not "5e+01".
  const double mag = std::abs(value);
  int first = 1;
  if (mag >= 1.0 && mag < 1e17) first = static_cast<int>(std::floor(std::log10(mag))) + 1;
  for (int precision = std::min(first, 17); precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

void writeTum(std::ostream& out, const Trajectory& trajectory, const std::string& header) {
  if (!header.empty()) out << "# " << header << '\n';
  for (const StampedPose& p : trajectory) {
    const Eigen::Quaterniond q(Mat3(p.pose.linear()));
    const Vec3 t = p.pose.translation();
    out << formatRoundTrip(p.t) << ' ' << formatRoundTrip(t.x()) << ' ' << formatRoundTrip(t.y())
        << ' ' << formatRoundTrip(t.z()) << ' ' << formatRoundTrip(q.x()) << ' '
        << formatRoundTrip(q.y()) << ' ' << formatRoundTrip(q.z()) << ' '
        << formatRoundTrip(q.w()) << '\n';
  }
}

bool writeTumFile(const std::string& path, const Trajectory& trajectory, std::string* error,
                  const std::string& header) {
  std::ofstream out(path);
  if (!out) {
    if (error != nullptr) *error = "cannot write '" + path + "'";
    return false;
  }
  writeTum(out, trajectory, header);
  out.flush();
  if (!out) {
    if (error != nullptr) *error = "write to '" + path + "' failed";
    return false;
  }
  return true;
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
