#include "dynamic_fusion_slam/core/eval/covariance_io.h"

#include "dynamic_fusion_slam/core/eval/tum_io.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <istream>
#include <ostream>

namespace dynamic_fusion_slam {
namespace core {
namespace eval {

namespace {
constexpr std::size_t kMaxProblems = 5;

void note(CovarianceReadResult* r, const std::string& why) {
  if (r->problems.size() < kMaxProblems) {
    r->problems.push_back("line " + std::to_string(r->lines_total) + ": " + why);
  }
}
}  // namespace

CovarianceReadResult readCovariances(std::istream& in) {
  CovarianceReadResult r;
  std::string line;
  std::vector<double> v;
  std::string reason;
  while (std::getline(in, line)) {
    ++r.lines_total;
    const LineKind kind = parseNumberLine(line, &v, &reason);
    if (kind == LineKind::Blank) continue;
    if (kind == LineKind::NonFinite) {
      ++r.skipped_nonfinite;
      note(&r, reason);
      continue;
    }
    if (kind == LineKind::Malformed || v.size() != 10) {
      ++r.skipped_malformed;
      note(&r, kind == LineKind::Malformed
                   ? reason
                   : "expected 10 numbers (t and 9 covariance entries), got " +
                         std::to_string(v.size()));
      continue;
    }
    StampedCovariance c;
    c.t = v[0];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) c.covariance(i, j) = v[1 + 3 * i + j];
    }
    const double scale = 1.0 + c.covariance.cwiseAbs().maxCoeff();
    if ((c.covariance - c.covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
      ++r.skipped_malformed;
      note(&r, "covariance is not symmetric");
      continue;
    }
    c.covariance = 0.5 * (c.covariance + c.covariance.transpose());
    r.covariances.push_back(c);
  }
  if (r.covariances.empty()) {
    r.error = "no covariances (" + std::to_string(r.lines_total) + " lines, " +
              std::to_string(r.skipped_malformed) + " malformed, " +
              std::to_string(r.skipped_nonfinite) + " non-finite)";
    return r;
  }
  std::stable_sort(r.covariances.begin(), r.covariances.end(),
                   [](const StampedCovariance& a, const StampedCovariance& b) { return a.t < b.t; });
  r.ok = true;
  return r;
}

CovarianceReadResult readCovariancesFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    CovarianceReadResult r;
    r.error = "cannot open '" + path + "'";
    return r;
  }
  CovarianceReadResult r = readCovariances(in);
  if (!r.ok) r.error = path + ": " + r.error;
  return r;
}

void writeCovariances(std::ostream& out, const std::vector<StampedCovariance>& covariances) {
  for (const StampedCovariance& c : covariances) {
    out << formatRoundTrip(c.t);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) out << ' ' << formatRoundTrip(c.covariance(i, j));
    }
    out << '\n';
  }
}

}  // namespace eval
}  // namespace core
}  // namespace dynamic_fusion_slam
