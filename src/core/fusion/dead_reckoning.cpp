#include "dynamic_fusion_slam/core/fusion/dead_reckoning.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {

std::string DeadReckoningOptions::validate() const {
  std::ostringstream err;
  if (init_samples < 10) err << "init_samples must be >= 10; ";
  if (!(position_noise_per_metre >= 0.0) || !(position_noise_per_second >= 0.0)) {
    err << "position noise must be >= 0; ";
  }
  return err.str();
}

bool parseDeadReckoningSource(const std::string& text, DeadReckoningOptions::Source& out) {
  if (text == "imu") {
    out = DeadReckoningOptions::Source::Imu;
  } else if (text == "odometry") {
    out = DeadReckoningOptions::Source::Odometry;
  } else if (text == "imu_odometry") {
    out = DeadReckoningOptions::Source::ImuOdometry;
  } else {
    return false;
  }
  return true;
}

DeadReckoning::DeadReckoning(const DeadReckoningOptions& options)
    : options_(options), odometry_sensor_(options.odometry_sensor) {}

std::string DeadReckoning::name() const {
  switch (options_.source) {
    case DeadReckoningOptions::Source::Imu: return "dead_reckoning_imu";
    case DeadReckoningOptions::Source::Odometry: return "dead_reckoning_odometry";
    case DeadReckoningOptions::Source::ImuOdometry: return "dead_reckoning_imu_odometry";
  }
  return "dead_reckoning";
}

void DeadReckoning::setInitialState(const NavState& state) {
  state_ = state;
  initialised_ = true;
  have_last_imu_ = false;
  init_buffer_.clear();
}

SensorStatus& DeadReckoning::statusOf(const std::string& id, SensorKind kind) {
  return statusEntry(status_, id, kind);
}

void DeadReckoning::tryInitialiseFromImu() {
  if (static_cast<int>(init_buffer_.size()) < options_.init_samples) return;
  NavState s;
  if (!initialiseAtRest(init_buffer_, s)) {
    // Moving from the start: take the attitude from gravity anyway, biases unknown (zero).
    Vec3 f = Vec3::Zero();
    for (const auto& x : init_buffer_) f += x.accel;
    s.pose.linear() =
        Eigen::Quaterniond::FromTwoVectors(f.normalized(), Vec3::UnitZ()).toRotationMatrix();
    s.t = init_buffer_.back().t;
  }
  state_ = s;
  initialised_ = true;
  last_imu_ = init_buffer_.back();
  have_last_imu_ = true;
  init_buffer_.clear();
}

bool DeadReckoning::addImu(const ImuSample& sample, std::string* why) {
  SensorStatus& st = statusOf("imu", SensorKind::Imu);
  InputVerdict v = checkImuSample(sample);
  if (v == InputVerdict::Ok) v = stamps_.accept("imu", sample.t);
  if (v != InputVerdict::Ok) {
    ++st.rejected;
    if (why) *why = std::string("imu sample refused: ") + inputVerdictName(v);
    return false;
  }
  ++st.accepted;
  st.last_stamp = sample.t;
  status_.t = std::max(status_.t, sample.t);
  if (options_.source == DeadReckoningOptions::Source::Odometry) return true;
  if (!initialised_) {
    init_buffer_.push_back(sample);
    tryInitialiseFromImu();
    return true;
  }
  if (!have_last_imu_) {
    last_imu_ = sample;
    have_last_imu_ = true;
    if (sample.t > state_.t) state_.t = sample.t;
    return true;
  }
  const NavState before = state_;
  if (options_.source == DeadReckoningOptions::Source::Imu) {
    strapdownStep(state_, last_imu_, sample);
    const double dt = sample.t - last_imu_.t;
    covariance_.topLeftCorner<3, 3>() +=
        Mat3::Identity() * (options_.position_noise_per_second * dt +
                            1e-2 * dt * dt * state_.velocity.squaredNorm());
  } else {
    // Attitude only: integrate the gyro, keep position (odometry gives translation).
    const double dt = sample.t - last_imu_.t;
    const Vec3 w = 0.5 * (last_imu_.gyro + sample.gyro) - state_.gyro_bias;
    state_.pose.linear() =
        Eigen::Quaterniond(state_.pose.linear() * expSO3(w * dt)).normalized().toRotationMatrix();
    state_.t = sample.t;
    (void)before;
  }
  if (!state_.pose.matrix().allFinite() || !state_.velocity.allFinite()) {
    state_ = before;  // never let a NaN into the state
    if (why) *why = "propagation produced a non-finite state; sample dropped";
    return false;
  }
  last_imu_ = sample;
  return true;
}

bool DeadReckoning::addMeasurement(const SensorMeasurement& m, std::string* why) {
  SensorStatus& st = statusOf(m.sensor_id, m.kind);
  InputVerdict v = checkMeasurement(m);
  // A refused input changes nothing, not even the last stamp of its sensor.
  if (v == InputVerdict::Ok && m.valid) v = stamps_.accept("meas/" + m.sensor_id, m.t_end);
  if (v != InputVerdict::Ok || !m.valid) {
    ++st.rejected;
    if (why) {
      *why = m.sensor_id + " measurement refused: " +
             (m.valid ? inputVerdictName(v) : "flagged invalid by its front-end");
    }
    return false;
  }
  st.last_stamp = m.t_end;
  st.dropouts += m.quality.dropout_count;
  status_.t = std::max(status_.t, m.t_end);
  if (options_.source == DeadReckoningOptions::Source::Imu) {
    ++st.accepted;
    st.weight = 0.0;  // not used by this baseline
    return true;
  }
  if (odometry_sensor_.empty() && !m.absolute) odometry_sensor_ = m.sensor_id;
  if (m.sensor_id != odometry_sensor_) {
    st.weight = 0.0;
    ++st.accepted;
    return true;
  }
  ++st.accepted;
  if (options_.source == DeadReckoningOptions::Source::Odometry) {
    if (!initialised_) {
      state_ = NavState();
      state_.t = m.t_start;
      initialised_ = true;
    }
    if (m.absolute) {
      state_.pose = m.pose;
    } else {
      state_.pose = state_.pose * m.pose;
      state_.pose.linear() =
          Eigen::Quaterniond(state_.pose.linear()).normalized().toRotationMatrix();
    }
    const Mat3 R = state_.pose.linear();
    covariance_.topLeftCorner<3, 3>() += R * m.covariance.topLeftCorner<3, 3>() * R.transpose();
    covariance_.bottomRightCorner<3, 3>() += m.covariance.bottomRightCorner<3, 3>();
    const double dt = m.t_end - m.t_start;
    if (dt > 0.0) state_.velocity = R * m.pose.translation() / dt;
    state_.t = m.t_end;
    return true;
  }
  // ImuOdometry: translation increment rotated by the IMU attitude.
  if (!initialised_) return true;  // waits for the IMU initialisation
  const Mat3 R = state_.pose.linear();
  const Vec3 dp = R * m.pose.translation();
  state_.pose.translation() += dp;
  const double dt = m.t_end - m.t_start;
  if (dt > 0.0) state_.velocity = dp / dt;
  covariance_.topLeftCorner<3, 3>() += R * m.covariance.topLeftCorner<3, 3>() * R.transpose() +
                                       Mat3::Identity() * options_.position_noise_per_metre *
                                           dp.norm();
  return true;
}

}  // namespace core
}  // namespace dynamic_fusion_slam
