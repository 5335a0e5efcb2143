#include "dynamic_fusion_slam/core/pipeline/input_log.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace {

constexpr const char* kHeader = "dfs_input_log 1";

/// Tokens of one line; numbers through strtod, so "nan" and "inf" (unset figures) read back.
class Reader {
 public:
  explicit Reader(const std::string& line) : is_(line) {}
  Reader& operator>>(std::string& s) {
    if (!(is_ >> s)) ok_ = false;
    return *this;
  }
  Reader& operator>>(double& v) {
    std::string t;
    if (!(is_ >> t)) {
      ok_ = false;
      return *this;
    }
    parse(t, &v);
    return *this;
  }
  Reader& operator>>(int& v) {
    double d = 0.0;
    *this >> d;
    if (!std::isfinite(d) || d != std::floor(d)) ok_ = false;
    v = ok_ ? static_cast<int>(d) : 0;
    return *this;
  }
  /// Reads @p v when the line has another token (left unchanged at the end of the line).
  Reader& optional(double& v) {
    std::string t;
    if (is_ >> t) parse(t, &v);
    return *this;
  }
  explicit operator bool() const { return ok_; }

 private:
  void parse(const std::string& t, double* v) {
    char* end = nullptr;
    *v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0') ok_ = false;
  }
  std::istringstream is_;
  bool ok_ = true;
};

void putPose(std::ostream& os, const Pose3& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const Vec3 p = pose.translation();
  os << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << q.x() << ' ' << q.y() << ' '
     << q.z() << ' ' << q.w();
}

void putVec(std::ostream& os, const Vec3& v) { os << ' ' << v.x() << ' ' << v.y() << ' ' << v.z(); }

bool getVec(Reader& is, Vec3* v) { return static_cast<bool>(is >> v->x() >> v->y() >> v->z()); }

bool getPose(Reader& is, Pose3* pose) {
  Vec3 p = Vec3::Zero();
  double qx = 0.0, qy = 0.0, qz = 0.0, qw = 0.0;
  if (!getVec(is, &p) || !(is >> qx >> qy >> qz >> qw)) return false;
  Eigen::Quaterniond q(qw, qx, qy, qz);
  if (!std::isfinite(q.norm()) || q.norm() < 0.5) return false;
  pose->setIdentity();
  pose->linear() = q.normalized().toRotationMatrix();
  pose->translation() = p;
  return p.allFinite();
}

void putState(std::ostream& os, const NavState& s) {
  os << "S " << s.t;
  putPose(os, s.pose);
  putVec(os, s.velocity);
  putVec(os, s.gyro_bias);
  putVec(os, s.accel_bias);
  os << '\n';
}

void putMeasurement(std::ostream& os, const SensorMeasurement& m) {
  const QualityFigures& f = m.quality;
  os << "M " << m.sensor_id << ' ' << static_cast<int>(m.kind) << ' ' << m.t_start << ' '
     << m.t_end << ' ' << (m.absolute ? 1 : 0) << ' ' << (m.valid ? 1 : 0);
  putPose(os, m.pose);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) os << ' ' << m.covariance(r, c);
  os << ' ' << f.feature_count << ' ' << f.tracked_count << ' ' << f.inlier_ratio << ' '
     << f.residual_rms;
  for (double e : f.hessian_eigenvalues) os << ' ' << e;
  os << ' ' << f.degeneracy;
  putVec(os, f.degenerate_direction);
  os << ' ' << f.entropy << ' ' << f.illumination_mean << ' ' << f.illumination_change << ' '
     << f.blur << ' ' << f.coverage << ' ' << (f.frozen ? 1 : 0) << ' ' << f.dropout_count << ' '
     << f.saturated_share << '\n';
}

bool getMeasurement(Reader& is, SensorMeasurement* m) {
  int kind = 0, absolute = 0, valid = 0, frozen = 0;
  if (!(is >> m->sensor_id >> kind >> m->t_start >> m->t_end >> absolute >> valid)) return false;
  if (kind < 0 || kind > static_cast<int>(SensorKind::Odometry)) return false;
  m->kind = static_cast<SensorKind>(kind);
  m->absolute = absolute != 0;
  m->valid = valid != 0;
  if (!getPose(is, &m->pose)) return false;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c)
      if (!(is >> m->covariance(r, c))) return false;
  QualityFigures& f = m->quality;
  if (!(is >> f.feature_count >> f.tracked_count >> f.inlier_ratio >> f.residual_rms)) return false;
  for (double& e : f.hessian_eigenvalues)
    if (!(is >> e)) return false;
  if (!(is >> f.degeneracy) || !getVec(is, &f.degenerate_direction)) return false;
  if (!(is >> f.entropy >> f.illumination_mean >> f.illumination_change >> f.blur >> f.coverage >>
        frozen >> f.dropout_count))
    return false;
  // saturated_share came later: logs written before it end after dropout_count (it stays -1).
  if (!is.optional(f.saturated_share)) return false;
  f.frozen = frozen != 0;
  return std::isfinite(m->t_start) && std::isfinite(m->t_end);
}

}  // namespace

bool saveInputLog(const std::string& path, const InputLog& log, std::string* error) {
  std::ofstream os(path);
  if (!os) {
    if (error) *error = "cannot write " + path;
    return false;
  }
  os.precision(17);
  os << kHeader << '\n';
  for (const auto& in : log.inputs) {
    if (in.imu) {
      os << "I " << in.sample.t;
      putVec(os, in.sample.gyro);
      putVec(os, in.sample.accel);
      os << '\n';
      continue;
    }
    const std::string& id = in.measurement.sensor_id;
    if (id.empty() || id.find_first_of(" \t\n") != std::string::npos) {
      if (error) *error = "sensor id '" + id + "' is empty or has white space";
      return false;
    }
    putMeasurement(os, in.measurement);
  }
  for (const auto& p : log.ground_truth) {
    os << "T " << p.t;
    putPose(os, p.pose);
    os << '\n';
  }
  for (const auto& s : log.ground_truth_states) putState(os, s);
  os.flush();
  if (!os) {
    if (error) *error = "write to " + path + " failed";
    return false;
  }
  return true;
}

bool loadInputLog(const std::string& path, InputLog* log, std::string* error) {
  std::ifstream is(path);
  if (!is) {
    if (error) *error = "cannot read " + path;
    return false;
  }
  std::string line;
  if (!std::getline(is, line) || line != kHeader) {
    if (error) *error = path + ": not a dfs_input_log (first line '" + line + "')";
    return false;
  }
  InputLog out;
  long number = 1;
  while (std::getline(is, line)) {
    ++number;
    if (line.empty()) continue;
    Reader ls(line);
    std::string tag;
    ls >> tag;
    bool ok = false;
    if (tag == "I") {
      RecordedInput in;
      ok = static_cast<bool>(ls >> in.sample.t) && getVec(ls, &in.sample.gyro) &&
           getVec(ls, &in.sample.accel) && std::isfinite(in.sample.t);
      if (ok) out.inputs.push_back(in);
    } else if (tag == "M") {
      RecordedInput in;
      in.imu = false;
      ok = getMeasurement(ls, &in.measurement);
      if (ok) out.inputs.push_back(in);
    } else if (tag == "T") {
      StampedPose p;
      ok = static_cast<bool>(ls >> p.t) && getPose(ls, &p.pose);
      if (ok) out.ground_truth.push_back(p);
    } else if (tag == "S") {
      NavState s;
      ok = static_cast<bool>(ls >> s.t) && getPose(ls, &s.pose) && getVec(ls, &s.velocity) &&
           getVec(ls, &s.gyro_bias) && getVec(ls, &s.accel_bias);
      if (ok) out.ground_truth_states.push_back(s);
    }
    if (!ok) {
      if (error) *error = path + ":" + std::to_string(number) + ": malformed record";
      return false;
    }
  }
  *log = std::move(out);
  return true;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
