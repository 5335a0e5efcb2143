#include "dynamic_fusion_slam/core/lidar/lidar_odometry.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"

#include <pcl/common/transforms.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kBridgeStampTolerance = 0.02;  ///< [s] IMU coverage of a bridged gap's ends
constexpr double kBridgeMaxImuInterval = 0.1;   ///< [s] longest hole in it
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
bool isRigid(const Pose3& T) {
  if (!T.matrix().allFinite()) return false;
  const Mat3 R = T.linear();
  return (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-6 && R.determinant() > 0.0;
}
void appendNote(std::string* note, const std::string& s) {
  if (s.empty()) return;
  if (!note->empty()) *note += "; ";
  *note += s;
}
}  // namespace

std::string LidarOdometryOptions::validate() const {
  std::ostringstream s;
  if (sensor_id.empty()) s << "sensor_id must not be empty; ";
  s << preprocess.validate() << features.validate() << map.validate() << registration.validate();
  const Mat3 R = R_lidar_imu;
  if (!R.allFinite() || (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0.0) {
    s << "R_lidar_imu must be a rotation matrix; ";
  }
  if (min_points < 10) s << "min_points must be >= 10; ";
  if (min_features < registration.min_correspondences) s << "min_features must be >= registration.min_correspondences; ";
  if (!(max_correction_translation > 0.0) || !(max_correction_rotation_deg > 0.0)) {
    s << "max_correction_* must be > 0; ";
  }
  if (!(max_time_gap > 0.0)) s << "max_time_gap must be > 0; ";
  if (!(max_bridged_gap >= 0.0) || !std::isfinite(max_bridged_gap)) s << "max_bridged_gap must be finite and >= 0; ";
  if (!(gap_min_inlier_fraction >= 0.0 && gap_min_inlier_fraction <= 1.0)) {
    s << "gap_min_inlier_fraction must be in [0, 1]; ";
  }
  if (!(scan_voxel >= 0.0)) s << "scan_voxel must be >= 0; ";
  if (!(fine_start_min_inlier_fraction >= 0.0 && fine_start_min_inlier_fraction <= 1.0)) {
    s << "fine_start_min_inlier_fraction must be in [0, 1]; ";
  }
  if (!(deskew_accel_gain >= 0.0) || !std::isfinite(deskew_accel_gain)) s << "deskew_accel_gain must be finite and >= 0; ";
  if (!(accel_mean_time > 0.0) || !std::isfinite(accel_mean_time)) s << "accel_mean_time must be finite and > 0; ";
  return s.str();
}

LidarOdometry::LidarOdometry(const LidarOdometryOptions& opt) : opt_(opt), map_(opt.map) {
  options_error_ = opt_.validate();
}

std::string LidarOdometry::setOptions(const LidarOdometryOptions& opt) {
  const std::string err = opt.validate();
  if (!err.empty()) return err;
  opt_ = opt;
  options_error_.clear();
  map_.setOptions(opt.map);
  return "";
}

double LidarOdometry::imuNeededFrom() const {
  return initialised_ ? last_t_end_ - opt_.max_time_gap : -std::numeric_limits<double>::infinity();
}

double lidarImuBufferSeconds(const LidarOdometryOptions& o) {
  return std::max(1.0, o.max_bridged_gap + o.max_time_gap);
}

double LidarOdometry::imuBufferSeconds() const { return lidarImuBufferSeconds(opt_); }

std::vector<ImuSample> imuSamplesFrom(const std::deque<ImuSample>& buffer, double from) {
  const auto first = std::lower_bound(buffer.begin(), buffer.end(), from,
                                      [](const ImuSample& s, double t) { return s.t < t; });
  return std::vector<ImuSample>(first, buffer.end());
}

bool appendImuSample(std::deque<ImuSample>* buffer, const ImuSample& s, double keep_seconds) {
  if (!buffer->empty() && !(s.t > buffer->back().t)) return false;
  buffer->push_back(s);
  while (buffer->size() > 2 && buffer->front().t < s.t - keep_seconds) buffer->pop_front();
  return true;
}

void LidarOdometry::reset() {
  map_.reset();
  map_needs_redeskew_ = false;
  init_scan_ = OrganizedScan();
  init_imu_.clear();
  initialised_ = false;
  pose_ = Pose3::Identity();
  have_velocity_ = false;
  last_rel_ = Pose3::Identity();
  last_dt_ = 0.0;
  last_inlier_ratio_ = -1.0;
  dropouts_ = 0;
  have_accel_mean_ = false;
  accel_mean_ = Vec3::Zero();
}

namespace {
/// Mean specific force of the finite samples of @p imu in [t0, t1], rotated by @p R; false if none.
bool meanAccel(const std::vector<ImuSample>& imu, double t0, double t1, const Mat3& R, Vec3* mean) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (const auto& s : imu) {
    if (!(s.t >= t0 && s.t <= t1) || !s.accel.allFinite()) continue;
    sum += s.accel;
    ++n;
  }
  if (n == 0) return false;
  *mean = R * (sum / n);
  return true;
}
/// The LiDAR's motion over a gap [t0, t1] at the constant LiDAR-frame velocity @p v along the
/// path the gyro of @p imu (IMU frame, rotated by @p R_lidar_imu) turned through. False unless
/// finite samples cover the whole gap (within @p tolerance at either end) with no hole longer
/// than @p max_interval: a gyro rate held across a hole turns its noise into degrees.
bool bridgeGap(const std::vector<ImuSample>& imu, double t0, double t1, const Mat3& R_lidar_imu, const Vec3& v,
               double tolerance, double max_interval, Pose3* out) {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  double t = t0;
  bool started = false;
  for (const auto& s : imu) {
    if (!s.gyro.allFinite() || s.t <= t0 - tolerance) continue;
    if (!started && s.t > t0 + tolerance) return false;
    started = true;
    const double step = std::min(s.t, t1) - t;
    if (step > max_interval) return false;
    if (step > 0.0) {
      // Midpoint: half the step's rotation before the translation, half after.
      const Mat3 half = expSO3(R_lidar_imu * s.gyro * (0.5 * step));
      R = R * half;
      p += R * v * step;
      R = R * half;
      t += step;
    }
    if (s.t >= t1) break;
  }
  if (!started || t < t1 - tolerance) return false;
  out->linear() = R;
  out->translation() = p;
  return true;
}
}  // namespace

bool LidarOdometry::deskewSweep(OrganizedScan* scan, const std::vector<ImuSample>* imu, const Pose3* motion,
                                std::string* imu_why) const {
  SweepMotion m;
  bool done = false;
  const Vec3 translation = motion != nullptr ? Vec3(motion->translation()) : Vec3::Zero();
  if (imu != nullptr) {
    std::string why;
    done = SweepMotion::fromImu(*imu, scan->stamp, scan->duration, opt_.R_lidar_imu, translation, &m, &why);
    if (!done && imu_why != nullptr) *imu_why = why;
  }
  if (!done && motion != nullptr) {
    m = SweepMotion::constantVelocity(*motion, scan->duration);
    done = true;
  }
  if (done) deskewToEnd(scan, m);
  return done;
}

void LidarOdometry::mapStarted(LidarResult* r, double stamp, double t_end, const std::string& reason) {
  last_stamp_ = stamp;
  last_t_end_ = t_end;
  have_velocity_ = false;
  r->map_initialised = true;
  r->keyframe_added = true;
  r->reason = reason;
  r->pose_odom = pose_;
}

LidarResult LidarOdometry::invalid(LidarResult r, const std::string& why) {
  r.valid = false;
  r.reason = why;
  r.measurement.valid = false;
  r.pose_odom = pose_;
  ++dropouts_;
  return r;
}

LidarResult LidarOdometry::process(const LidarSweep& sweep, const std::vector<ImuSample>* imu,
                                   const Pose3* prediction) {
  const auto t0 = Clock::now();
  LidarResult r;
  r.measurement.sensor_id = opt_.sensor_id;
  r.measurement.kind = SensorKind::Lidar;
  r.measurement.absolute = false;
  r.measurement.valid = false;
  r.pose_odom = pose_;
  if (!options_error_.empty()) return invalid(r, "invalid options: " + options_error_);
  if (!std::isfinite(sweep.stamp)) return invalid(r, "non-finite sweep stamp");
  if (initialised_) {
    if (sweep.stamp == last_stamp_) return invalid(r, "duplicate sweep stamp");
    if (sweep.stamp < last_stamp_) return invalid(r, "non-monotonic sweep stamp (older than the previous)");
  }
  if (opt_.reject_frozen) {
    const std::uint64_t h = sweepHash(sweep);
    if (have_hash_ && h == last_hash_ && !sweep.points.empty()) {
      return invalid(r, "frozen sweep (points identical to the previous sweep's)");
    }
    have_hash_ = true;
    last_hash_ = h;
  }

  // --- preprocessing ----------------------------------------------------------------------
  OrganizedScan scan;
  std::string why;
  const bool organised = organizeSweep(sweep, opt_.preprocess, &scan, &r.preprocess, &why);
  appendNote(&r.note, r.preprocess.note);
  r.timing.preprocess_ms = msSince(t0);
  if (!organised) return invalid(r, why);
  if (static_cast<int>(r.preprocess.kept_points) < opt_.min_points) {
    std::ostringstream s;
    s << "too few valid points (" << r.preprocess.kept_points << " of " << r.preprocess.input_points << ")";
    return invalid(r, s.str());
  }
  const double t_end = sweep.stamp + scan.duration;
  if (initialised_ && !(t_end > last_t_end_)) return invalid(r, "sweep ends before the previous one");
  r.measurement.t_start = initialised_ ? last_t_end_ : t_end;
  r.measurement.t_end = t_end;

  // --- motion guess over [last_t_end, t_end] --------------------------------------------
  const double dt = initialised_ ? t_end - last_t_end_ : 0.0;
  Pose3 guess = Pose3::Identity();
  bool have_guess = false;
  if (prediction != nullptr) {
    if (isRigid(*prediction)) {
      guess = *prediction;
      have_guess = true;
    } else {
      appendNote(&r.note, "prediction not a finite rigid transform: ignored");
    }
  }
  if (!have_guess && initialised_ && have_velocity_ && dt < opt_.max_time_gap && last_dt_ > 0.0) {
    guess = scaleMotion(last_rel_, dt / last_dt_);
    have_guess = true;
  }
  // A gap the sweeps dropped out of (see max_bridged_gap): at the last step's velocity along
  // the gyro's path, when the IMU covers all of it.
  bool bridged = false;
  if (!have_guess && initialised_ && have_velocity_ && last_dt_ > 0.0 && imu != nullptr &&
      dt >= opt_.max_time_gap && dt <= opt_.max_bridged_gap) {
    const Vec3 v = last_rel_.translation() / last_dt_;
    bridged = bridgeGap(*imu, last_t_end_, t_end, opt_.R_lidar_imu, v, kBridgeStampTolerance,
                        kBridgeMaxImuInterval, &guess);
    have_guess = bridged;
    std::ostringstream s;
    s << "gap of " << dt << " s "
      << (bridged ? "bridged at the last step's velocity along the gyro's path" : "not bridged (the IMU does not cover it)");
    appendNote(&r.note, s.str());
  }
  if (initialised_ && imu != nullptr && prediction == nullptr && !bridged) {
    SweepMotion gap;
    std::string imu_why;
    if (SweepMotion::fromImu(*imu, last_t_end_, dt, opt_.R_lidar_imu, guess.translation(), &gap, &imu_why)) {
      guess.linear() = gap.startToEnd().linear();  // gyro rotation beats constant velocity
      have_guess = true;
    }
  }
  if (opt_.imu_velocity_guess && initialised_ && imu != nullptr && prediction == nullptr && have_velocity_ &&
      have_accel_mean_ && dt < opt_.max_time_gap && last_dt_ > 0.0) {
    // The velocity change between the two intervals' midpoints from the accelerometer.
    Vec3 a_now;
    if (meanAccel(*imu, last_t_end_ - 0.5 * dt, last_t_end_ + 0.5 * dt, opt_.R_lidar_imu, &a_now)) {
      guess.translation() += (0.5 * (last_dt_ + dt) * dt) * (a_now - accel_mean_);
      appendNote(&r.note, "IMU velocity guess");
    }
  }

  // --- deskew to the sweep end ------------------------------------------------------------
  // The translation over the sweep is known only from a prediction or a velocity; the gyro
  // alone gives the rotation. A sweep deskewed without it (the first two: no velocity yet) is
  // kept raw so that it can be deskewed again once the first registration gives a velocity.
  const auto t1 = Clock::now();
  const bool translation_known = prediction != nullptr ? have_guess : have_velocity_ && have_guess;
  const bool keep_raw = opt_.deskew && scan.duration > 0.0 && !translation_known &&
                        (!initialised_ || map_needs_redeskew_);
  OrganizedScan raw;
  if (keep_raw) raw = scan;
  if (opt_.deskew && scan.duration > 0.0) {
    const double frac = dt > 0.0 ? scan.duration / dt : 0.0;
    const Pose3 sweep_motion = have_guess ? scaleMotion(guess, frac) : Pose3::Identity();
    std::string imu_why;
    deskewSweep(&scan, imu, have_guess ? &sweep_motion : nullptr, &imu_why);
    if (!imu_why.empty()) appendNote(&r.note, "IMU deskew refused (" + imu_why + "): constant velocity");
  }
  r.timing.deskew_ms = msSince(t1);

  // --- features ---------------------------------------------------------------------------
  const auto t2 = Clock::now();
  FeatureSet feats = extractFeatures(scan, opt_.features, &r.features);
  r.timing.features_ms = msSince(t2);
  if (static_cast<int>(feats.planes->size()) < opt_.min_features) {
    std::ostringstream s;
    s << "too few planar features (" << feats.planes->size() << ")";
    return invalid(r, s.str());
  }

  // --- first sweep: initialise the map -----------------------------------------------------
  if (!initialised_ || map_.empty()) {
    const auto t4 = Clock::now();
    if (!map_.addKeyframe(pose_, feats)) return invalid(r, "map initialisation refused the features");
    map_needs_redeskew_ = keep_raw;
    if (map_needs_redeskew_) {
      init_scan_ = std::move(raw);
      init_imu_.clear();
      if (imu != nullptr) init_imu_ = *imu;
    }
    r.timing.map_ms = msSince(t4);
    initialised_ = true;
    mapStarted(&r, sweep.stamp, t_end, "first sweep: local map initialised (no relative measurement yet)");
    r.timing.total_ms = msSince(t0);
    return r;
  }

  // --- registration -----------------------------------------------------------------------
  const auto t3 = Clock::now();
  const Pose3 initial = pose_ * guess;
  const bool good_guess = have_guess && (prediction != nullptr || have_velocity_);
  auto plausibleFrom = [&](const RegistrationResult& reg, const Pose3& from) {
    const Pose3 corr = from.inverse() * reg.T_target_source;
    return reg.ok && isRigid(reg.T_target_source) && corr.translation().norm() <= opt_.max_correction_translation &&
           logSO3(corr.linear()).norm() <= opt_.max_correction_rotation_deg * M_PI / 180.0;
  };
  auto plausible = [&](const RegistrationResult& reg) { return plausibleFrom(reg, initial); };
  if (opt_.fine_start_with_guess && good_guess) {
    RegistrationOptions fine = opt_.registration;
    fine.initial_correspondence_distance = fine.max_correspondence_distance;
    fine.initial_point_to_plane = fine.max_point_to_plane;
    r.registration = registerFeatures(feats, map_.map(), initial, fine);
    const bool lost_inliers =
        last_inlier_ratio_ > 0.0 &&
        r.registration.inlier_ratio < opt_.fine_start_min_inlier_fraction * last_inlier_ratio_;
    if (!plausible(r.registration) || lost_inliers) {
      const RegistrationResult first = r.registration;
      RegistrationResult coarse = registerFeatures(feats, map_.map(), initial, opt_.registration);
      coarse.search_ms += first.search_ms;
      coarse.solve_ms += first.solve_ms;
      const bool keep_first = plausible(first) && !(plausible(coarse) && coarse.inlier_ratio > first.inlier_ratio);
      if (keep_first) {
        r.registration.search_ms = coarse.search_ms;
        r.registration.solve_ms = coarse.solve_ms;
      } else {
        r.registration = coarse;
      }
      appendNote(&r.note, lost_inliers && plausible(first)
                              ? "fine-start registration lost inliers: coarse-to-fine again"
                              : "fine-start registration failed: coarse-to-fine again");
    }
  } else {
    r.registration = registerFeatures(feats, map_.map(), initial, opt_.registration);
  }
  if (r.registration.ok && map_needs_redeskew_ && dt > 0.0) {
    // First velocity: deskew the first sweep (and this one, if its translation was unknown)
    // again with it, rebuild the map, register again.
    const Pose3 rel0 = pose_.inverse() * r.registration.T_target_source;
    OrganizedScan first = std::move(init_scan_);
    const Pose3 m0 = scaleMotion(rel0, first.duration / dt);
    deskewSweep(&first, init_imu_.empty() ? nullptr : &init_imu_, &m0, nullptr);
    const FeatureSet f0 = extractFeatures(first, opt_.features);
    LocalMap rebuilt(opt_.map);
    if (rebuilt.addKeyframe(pose_, f0)) {
      FeatureStats fstats = r.features;
      FeatureSet f1 = feats;
      if (keep_raw) {
        const Pose3 m1 = scaleMotion(rel0, raw.duration / dt);
        deskewSweep(&raw, imu, &m1, nullptr);
        f1 = extractFeatures(raw, opt_.features, &fstats);
      }
      RegistrationResult again = registerFeatures(f1, rebuilt.map(), r.registration.T_target_source, opt_.registration);
      if (again.ok && static_cast<int>(f1.planes->size()) >= opt_.min_features) {
        map_ = rebuilt;
        r.registration = again;
        r.features = fstats;
        feats = f1;
        if (keep_raw) scan = std::move(raw);
        appendNote(&r.note, "first sweep re-deskewed with the first velocity");
      }
    }
    map_needs_redeskew_ = false;
    init_scan_ = OrganizedScan();
    init_imu_.clear();
  }
  Pose3 start = initial;
  if (bridged) {
    // The robot may have stopped during the gap: registered from the standstill guess
    // (rotation kept) as well; a guess metres off slides into a wrong minimum of the map
    // rather than failing, so the result with the larger inlier share is kept.
    Pose3 standstill = guess;
    standstill.translation().setZero();
    const RegistrationResult still = registerFeatures(feats, map_.map(), pose_ * standstill, opt_.registration);
    std::ostringstream s;
    s << "inlier share bridged " << r.registration.inlier_ratio << ", from standstill " << still.inlier_ratio;
    if (plausibleFrom(still, pose_ * standstill) &&
        (!plausible(r.registration) || still.inlier_ratio > r.registration.inlier_ratio)) {
      r.registration = still;
      start = pose_ * standstill;
      s << ": registered from standstill";
    }
    appendNote(&r.note, s.str());
  }
  r.timing.registration_ms = msSince(t3);
  if (dt >= opt_.max_time_gap && opt_.gap_min_inlier_fraction > 0.0 && last_inlier_ratio_ > 0.0 &&
      !(r.registration.ok && r.registration.inlier_ratio >= opt_.gap_min_inlier_fraction * last_inlier_ratio_)) {
    // Lost after a gap (see gap_min_inlier_fraction): a new map from this sweep, at the guess.
    std::ostringstream s;
    s << "lost after a gap: " << dt << " s, inlier share " << r.registration.inlier_ratio << " against "
      << last_inlier_ratio_ << " before it; local map restarted, no measurement";
    const Pose3 restart = pose_ * guess;
    map_.reset();
    if (!map_.addKeyframe(restart, feats)) return invalid(r, "map restart after a gap refused the features");
    pose_ = restart;
    last_inlier_ratio_ = -1.0;
    mapStarted(&r, sweep.stamp, t_end, s.str());
    r.map_restarted = true;
    r.timing.total_ms = msSince(t0);
    return r;
  }
  if (!r.registration.ok) return invalid(r, "registration failed: " + r.registration.reason);
  const Pose3 T = r.registration.T_target_source;
  if (!plausibleFrom(r.registration, start)) {
    return invalid(r, "registration moved implausibly far from the guess");
  }
  if (!r.registration.covariance.allFinite()) return invalid(r, "non-finite covariance");

  const Pose3 rel = pose_.inverse() * T;
  r.valid = true;
  r.measurement.valid = true;
  r.measurement.pose = rel;
  r.measurement.covariance = r.registration.covariance;
  if (imu != nullptr && prediction == nullptr && dt > 0.0) {
    // Constant-velocity deskew under acceleration (see deskew_accel_gain).
    const double t_start = r.measurement.t_start;
    Vec3 a_now, a_interval;
    if (meanAccel(*imu, t_start - 0.5 * dt, t_start + 0.5 * dt, opt_.R_lidar_imu, &a_now) &&
        meanAccel(*imu, t_start, t_end, opt_.R_lidar_imu, &a_interval)) {
      if (have_accel_mean_) {
        const Vec3 a = (opt_.deskew_accel_gain * dt * dt) * (a_now - accel_mean_);
        r.measurement.covariance.topLeftCorner<3, 3>() += a * a.transpose();
        const double w = std::min(1.0, dt / opt_.accel_mean_time);
        accel_mean_ = (1.0 - w) * accel_mean_ + w * a_interval;
      } else {
        accel_mean_ = a_interval;
        have_accel_mean_ = true;
      }
    }
  }
  QualityFigures& q = r.measurement.quality;
  q.feature_count = static_cast<int>(feats.edges->size() + feats.planes->size());
  q.tracked_count = r.registration.edge_correspondences + r.registration.plane_correspondences;
  q.inlier_ratio = r.registration.inlier_ratio;
  q.residual_rms = r.registration.residual_rms;
  q.hessian_eigenvalues = r.registration.analysis.eigenvalues;
  q.degeneracy = r.registration.analysis.degeneracy;
  q.degenerate_direction = r.registration.analysis.degenerate_direction;
  q.dropout_count = dropouts_;
  dropouts_ = 0;

  last_rel_ = rel;
  last_dt_ = dt;
  last_inlier_ratio_ = r.registration.inlier_ratio;
  have_velocity_ = dt < opt_.max_time_gap;
  pose_ = T;
  last_stamp_ = sweep.stamp;
  last_t_end_ = t_end;
  r.pose_odom = T;

  const auto t4 = Clock::now();
  if (map_.needsKeyframe(T)) r.keyframe_added = map_.addKeyframe(T, feats);
  if (opt_.want_registered_scan) {
    r.registered_scan.reset(new Cloud);
    pcl::transformPointCloud(*voxelDownsample(*toCloud(scan), opt_.scan_voxel), *r.registered_scan,
                             Eigen::Affine3f(T.matrix().cast<float>()));
  }
  r.timing.map_ms = msSince(t4);
  r.timing.total_ms = msSince(t0);
  return r;
}

RegistrationResult registerSweeps(const LidarSweep& source, const LidarSweep& target, const Pose3& initial,
                                  const LidarOdometryOptions& opt) {
  RegistrationResult res;
  const std::string err = opt.validate();
  if (!err.empty()) {
    res.reason = "invalid options: " + err;
    return res;
  }
  OrganizedScan s, t;
  PreprocessStats st;
  std::string why;
  if (!organizeSweep(source, opt.preprocess, &s, &st, &why)) {
    res.reason = "source: " + why;
    return res;
  }
  if (!organizeSweep(target, opt.preprocess, &t, &st, &why)) {
    res.reason = "target: " + why;
    return res;
  }
  const FeatureSet fs = extractFeatures(s, opt.features);
  const FeatureSet ft = extractFeatures(t, opt.features);
  FeatureMap map;
  map.build(voxelDownsample(*ft.map_edges, opt.map.edge_voxel), voxelDownsample(*ft.map_planes, opt.map.plane_voxel));
  return registerFeatures(fs, map, initial, opt.registration);
}

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
