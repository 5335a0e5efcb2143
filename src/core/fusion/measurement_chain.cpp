#include "dynamic_fusion_slam/core/fusion/measurement_chain.h"

#include "dynamic_fusion_slam/core/fusion/innovation_gate.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {

std::string ChainOptions::validate() const {
  std::ostringstream why;
  const auto nonneg = [&why](const char* n, double v) {
    if (!(v >= 0.0) || !std::isfinite(v)) why << n << " must be finite and >= 0; ";
  };
  nonneg("span", span);
  nonneg("stamp_tolerance", stamp_tolerance);
  nonneg("lidar_drift_translation", lidar_drift_translation);
  nonneg("lidar_drift_rotation", lidar_drift_rotation);
  nonneg("lidar_drift_per_sigma", lidar_drift_per_sigma);
  nonneg("lidar_drift_rotation_per_sigma", lidar_drift_rotation_per_sigma);
  nonneg("visual_drift_translation", visual_drift_translation);
  nonneg("visual_drift_rotation", visual_drift_rotation);
  nonneg("slip_restart_ratio", slip_restart_ratio);
  if (!(max_step > 0.0)) why << "max_step must be > 0; ";
  if (!(frame_anchor_scale > 0.0) || !std::isfinite(frame_anchor_scale)) {
    why << "frame_anchor_scale must be finite and > 0; ";
  }
  if (!(max_degeneracy >= 0.0 && max_degeneracy <= 1.0)) why << "max_degeneracy must be in [0, 1]; ";
  if (!(consistency_gate > 0.0)) why << "consistency_gate must be > 0; ";
  if (degenerate_min_run < 1) why << "degenerate_min_run must be >= 1; ";
  if (!(degenerate_direction_tolerance >= 0.0 && degenerate_direction_tolerance <= M_PI / 2)) {
    why << "degenerate_direction_tolerance must be in [0, pi/2]; ";
  }
  return why.str();
}

MeasurementChains::MeasurementChains(const ChainOptions& options) : options_(options) {}

bool MeasurementChains::chains(const SensorMeasurement& m) const {
  return options_.span > 0.0 && !m.absolute &&
         (m.kind == SensorKind::Lidar || m.kind == SensorKind::Stereo ||
          m.kind == SensorKind::Rgbd);
}

void MeasurementChains::restart(Chain* c, double t) const {
  c->anchor = t;
  c->last = t;
  c->pose = Pose3::Identity();
  c->links = 0;
  c->path = 0.0;
  c->slip.setZero();
  c->trusted = true;
  c->anchor_cov.setZero();
  c->sigma_sum_t = 0.0;
  c->sigma_sum_r = 0.0;
}

namespace {

/// Square root of the middle eigenvalue of a 3x3 covariance (0 when not finite).
double middleSigma(const Mat3& cov) {
  if (!cov.allFinite()) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Mat3> es(cov, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(es.eigenvalues()(1), 0.0));
}

}  // namespace

bool MeasurementChains::slipExceedsStep(const Chain& c, const SensorMeasurement& m) const {
  if (!(options_.slip_restart_ratio > 0.0) || !c.slip.allFinite() || c.slip.isZero(0.0)) return false;
  const Eigen::SelfAdjointEigenSolver<Mat3> es(c.slip);
  const double slip_var = es.eigenvalues()(2);
  // The slip's direction in the frame the step starts from (the chain's end).
  const Vec3 u = c.pose.linear().transpose() * es.eigenvectors().col(2);
  const double step_var = u.dot(m.covariance.topLeftCorner<3, 3>() * u);
  const double k = options_.slip_restart_ratio;
  return std::isfinite(step_var) && slip_var > k * k * std::max(step_var, 0.0);
}

SensorMeasurement MeasurementChains::extend(const SensorMeasurement& m,
                                            const std::function<bool(double)>& pose_known) {
  auto it = chains_.find(m.sensor_id);
  const bool short_step = m.t_end - m.t_start <= options_.max_step;
  const bool follows = it != chains_.end() && short_step &&
                       std::abs(m.t_start - it->second.last) <= options_.stamp_tolerance &&
                       m.t_end - it->second.anchor <= options_.span &&
                       pose_known(it->second.anchor);
  // A degenerate step is chained only inside a lasting degeneracy along a steady direction
  // (a corridor); an isolated flagged step (the first registration after a dropout or fog,
  // wrong in every direction) is fused alone, as any untrusted step.
  const bool flagged = m.quality.degeneracy > options_.max_degeneracy;
  const bool has_direction =
      m.quality.degenerate_direction.allFinite() && m.quality.degenerate_direction.norm() > 0.5;
  const Vec3 dir = has_direction ? Vec3(m.quality.degenerate_direction.normalized()) : Vec3::Zero();
  DegenerateRun& run = runs_[m.sensor_id];
  runs_before_[m.sensor_id] = run;
  const bool steady = flagged && has_direction && run.steps > 0 &&
                      std::abs(dir.dot(run.direction)) >= std::cos(options_.degenerate_direction_tolerance);
  run.steps = flagged && has_direction ? (steady ? run.steps + 1 : 1) : 0;
  run.direction = dir;
  const bool degenerate =
      flagged && options_.chain_degenerate && steady && run.steps >= options_.degenerate_min_run;
  const bool trusted = short_step && (!flagged || degenerate);
  const bool slipped = follows && !flagged && slipExceedsStep(it->second, m);
  const bool continues = follows && trusted && !slipped;
  Chain& c = chains_[m.sensor_id];
  if (!continues) restart(&c, m.t_start);
  c.pose = c.pose * m.pose;
  c.pose.linear() = Eigen::Quaterniond(c.pose.linear()).normalized().toRotationMatrix();
  if (degenerate) {
    // The front-end's frame slips with the registration along the degenerate direction: that
    // part of the step's variance accumulates (in the anchor frame) instead of cancelling.
    const Vec3 d = m.quality.degenerate_direction.normalized();
    const double var = d.dot(m.covariance.topLeftCorner<3, 3>() * d);
    const Vec3 da = c.pose.linear() * d;
    if (std::isfinite(var) && var > 0.0) c.slip += var * da * da.transpose();
  }
  c.last = m.t_end;
  c.path += m.pose.translation().norm();
  if (m.kind == SensorKind::Lidar) {  // only the LiDAR drift follows the steps' sigma
    c.sigma_sum_t += middleSigma(m.covariance.topLeftCorner<3, 3>());
    c.sigma_sum_r += middleSigma(m.covariance.bottomRightCorner<3, 3>());
  }
  c.trusted = trusted;
  ++c.links;
  if (c.links == 1) c.anchor_cov = m.covariance;
  SensorMeasurement z = m;
  z.t_start = c.anchor;
  z.pose = c.pose;
  if (c.links > 1) {
    const bool lidar = m.kind == SensorKind::Lidar;
    double rate_t = options_.visual_drift_translation, rate_r = options_.visual_drift_rotation;
    if (lidar) {  // the fixed part plus the one the registrations' precision sets
      rate_t = options_.lidar_drift_translation + options_.lidar_drift_per_sigma * c.sigma_sum_t / c.links;
      rate_r = options_.lidar_drift_rotation + options_.lidar_drift_rotation_per_sigma * c.sigma_sum_r / c.links;
    }
    const double st = rate_t * c.path;
    const double sr = rate_r * c.path;
    z.covariance = (options_.frames ? 1.0 : 2.0) * m.covariance;
    z.covariance.topLeftCorner<3, 3>() += Mat3::Identity() * st * st;
    z.covariance.bottomRightCorner<3, 3>() += Mat3::Identity() * sr * sr;
    const Mat3 R = c.pose.linear();
    z.covariance.topLeftCorner<3, 3>() += R.transpose() * c.slip * R;
  }
  return z;
}

void MeasurementChains::close(const std::string& sensor_id, double t_end, bool refused) {
  auto it = chains_.find(sensor_id);
  if (it == chains_.end()) return;
  Chain& c = it->second;
  if (!c.trusted || (refused && c.links <= 1)) {
    restart(&c, t_end);
  }
}

void MeasurementChains::reset(const std::string& sensor_id) {
  chains_.erase(sensor_id);
  runs_.erase(sensor_id);
  runs_before_.erase(sensor_id);
}

double untiltedMahalanobisSquared(const Vec6& nu, const Mat6& cov, const Mat3& R_world_body) {
  Mat6 T = Mat6::Identity();
  T.bottomRightCorner<3, 3>() = R_world_body;
  const Vec6 w = T * nu;
  const Mat6 C = T * cov * T.transpose();
  const int keep[4] = {0, 1, 2, 5};
  Eigen::VectorXd v(4);
  Eigen::MatrixXd S(4, 4);
  for (int i = 0; i < 4; ++i) {
    v(i) = w(keep[i]);
    for (int j = 0; j < 4; ++j) S(i, j) = C(keep[i], keep[j]);
  }
  return mahalanobisSquared(v, S);
}

bool MeasurementChains::consistent(double d2) const {
  return std::isfinite(d2) && d2 <= options_.consistency_gate * options_.consistency_gate;
}

void MeasurementChains::restartWith(const SensorMeasurement& m) {
  chains_.erase(m.sensor_id);
  // The step was counted by its extend(): repeat it from the run as it was before, so the run
  // and the trust decision see the step once.
  auto before = runs_before_.find(m.sensor_id);
  if (before != runs_before_.end()) runs_[m.sensor_id] = before->second;
  extend(m, [](double) { return false; });
}

double MeasurementChains::anchor(const std::string& sensor_id) const {
  auto it = chains_.find(sensor_id);
  return it == chains_.end() ? std::numeric_limits<double>::quiet_NaN() : it->second.anchor;
}

Mat6 MeasurementChains::anchorCovariance(const std::string& sensor_id) const {
  auto it = chains_.find(sensor_id);
  return it == chains_.end() ? Mat6(Mat6::Zero()) : it->second.anchor_cov;
}

int MeasurementChains::links(const std::string& sensor_id) const {
  auto it = chains_.find(sensor_id);
  return it == chains_.end() ? 0 : it->second.links;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
