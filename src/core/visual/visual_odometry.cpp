#include "dynamic_fusion_slam/core/visual/visual_odometry.h"

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace visual {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string prefixed(const std::string& prefix, const std::string& err) {
  return err.empty() ? std::string() : prefix + err;
}

}  // namespace

std::string VisualOdometryOptions::validate() const {
  std::ostringstream os;
  if (sensor_id.empty()) os << "sensor_id must not be empty; ";
  const Mat3 R = T_body_camera.linear();
  if (!T_body_camera.matrix().allFinite() || (R * R.transpose() - Mat3::Identity()).norm() > 1e-6 ||
      R.determinant() < 0.0)
    os << "T_body_camera is not a finite rigid transform; ";
  if (min_keyframe_landmarks < 6) os << "min_keyframe_landmarks must be >= 6; ";
  if (!(max_speed_mps > 0.0)) os << "max_speed_mps must be > 0; ";
  if (!(max_rotation_rate > 0.0)) os << "max_rotation_rate must be > 0; ";
  if (max_dropped_frames < 0) os << "max_dropped_frames must be >= 0; ";
  if (!(max_stereo_offset_s >= 0.0)) os << "max_stereo_offset_s must be >= 0; ";
  if (!(covariance_scale_translation > 0.0) || !std::isfinite(covariance_scale_translation))
    os << "covariance_scale_translation must be > 0 and finite; ";
  if (!(covariance_scale_rotation > 0.0) || !std::isfinite(covariance_scale_rotation))
    os << "covariance_scale_rotation must be > 0 and finite; ";
  os << prefixed("tracker: ", tracker.validate()) << prefixed("stereo: ", stereo.validate())
     << prefixed("motion: ", motion.validate()) << prefixed("keyframe: ", keyframe.validate())
     << prefixed("quality: ", quality.validate())
     << prefixed("straight_edge: ", straight_edge.validate());
  return os.str();
}

VisualOdometry::VisualOdometry(const VisualOdometryOptions& options)
    : options_(options),
      options_error_(options.validate()),
      quality_(options.quality),
      tracker_(options.tracker),
      matcher_(options.stereo),
      estimator_(options.motion),
      selector_(options.keyframe) {}

bool VisualOdometry::setStereoRig(const StereoRig& rig, std::string* why) {
  if (!rig.configured()) {
    if (why) *why = "stereo rig not configured";
    return false;
  }
  rig_ = rig;
  mode_ = Mode::Stereo;
  K_ = rig.intrinsics();
  T_body_rect_ = options_.T_body_camera * rig.rawFromRectified();
  reset();
  return true;
}

bool VisualOdometry::setRgbdCamera(const RgbdCamera& camera, std::string* why) {
  if (!camera.configured()) {
    if (why) *why = "RGB-D camera not configured";
    return false;
  }
  rgbd_ = camera;
  mode_ = Mode::Rgbd;
  K_ = camera.intrinsics();
  T_body_rect_ = options_.T_body_camera * camera.rawFromRectified();
  reset();
  return true;
}

void VisualOdometry::reset() {
  quality_.reset();
  tracker_.reset();
  has_frame_ = has_keyframe_ = false;
  last_t_ = keyframe_t_ = 0.0;
  T_kf_prev_ = Pose3::Identity();
  landmarks_.clear();
  keyframe_landmarks_ = 0;
  median_depth_ = 0.0;
  dropout_count_ = 0;
  consecutive_drops_ = 0;
  last_image_.release();
  last_outliers_.clear();
}

VisualOdometryResult VisualOdometry::reject(VisualOdometryResult r, const std::string& why) {
  r.measurement.valid = false;
  r.accepted = false;
  r.reason = why;
  ++dropout_count_;
  r.measurement.quality.dropout_count = dropout_count_;
  return r;
}

VisualOdometryResult VisualOdometry::startResult(double t, SensorKind kind) const {
  VisualOdometryResult res;
  res.measurement.sensor_id = options_.sensor_id;
  res.measurement.kind = kind;
  res.measurement.valid = false;  // until a well-conditioned motion is found
  res.measurement.t_start = has_frame_ ? last_t_ : t;
  res.measurement.t_end = t;
  return res;
}

std::string VisualOdometry::admissionError(double t, Mode mode, const cv::Mat& image,
                                           const cv::Mat& second,
                                           const char* size_mismatch) const {
  if (!options_error_.empty()) return "invalid options: " + options_error_;
  if (mode_ != mode) {
    return mode == Mode::Stereo ? "no stereo camera model configured"
                                : "no RGB-D camera model configured";
  }
  if (!std::isfinite(t)) return "stamp is not finite";
  if (has_frame_ && !(t > last_t_)) {
    std::ostringstream os;
    os.precision(17);
    os << "stamp " << t << " not after the last accepted " << last_t_
       << " (duplicate or out of order)";
    return os.str();
  }
  if (image.empty() || second.empty()) return "empty image";
  if (image.size() != second.size()) return size_mismatch;
  const CameraCalibration& c =
      mode == Mode::Stereo ? rig_.left().calibration() : rgbd_.camera().calibration();
  if (image.cols != c.width || image.rows != c.height) {
    std::ostringstream os;
    os << "image size " << image.cols << "x" << image.rows << " does not match the calibration "
       << c.width << "x" << c.height;
    return os.str();
  }
  return "";
}

bool VisualOdometry::toMono(const cv::Mat& in, cv::Mat* out, std::string* why) const {
  if (in.type() == CV_8UC1) {
    *out = in;
    return true;
  }
  if (options_.convert_color && in.type() == CV_8UC3) {
    cv::cvtColor(in, *out, cv::COLOR_BGR2GRAY);
    return true;
  }
  if (options_.convert_color && in.type() == CV_8UC4) {
    cv::cvtColor(in, *out, cv::COLOR_BGRA2GRAY);
    return true;
  }
  *why = "unsupported image type " + cv::typeToString(in.type()) + " (expected 8-bit mono" +
         (options_.convert_color ? " or 8-bit BGR/BGRA)" : ")");
  return false;
}

VisualOdometryResult VisualOdometry::processStereo(double t, const cv::Mat& left,
                                                   const cv::Mat& right) {
  const Clock::time_point t0 = Clock::now();
  VisualOdometryResult res = startResult(t, SensorKind::Stereo);
  const std::string refused =
      admissionError(t, Mode::Stereo, left, right, "left and right image sizes differ");
  if (!refused.empty()) return reject(res, refused);
  cv::Mat l, r;
  std::string why;
  if (!toMono(left, &l, &why)) return reject(res, "left: " + why);
  if (!toMono(right, &r, &why)) return reject(res, "right: " + why);
  const Clock::time_point t1 = Clock::now();
  const cv::Mat rect = rig_.left().rectify(l);
  res.timing.rectify_ms = msSince(t1);
  res = processFrame(t, rect, r, res);
  res.timing.total_ms = msSince(t0);
  return res;
}

VisualOdometryResult VisualOdometry::processStereo(double t_left, double t_right,
                                                   const cv::Mat& left, const cv::Mat& right) {
  if (!(std::abs(t_left - t_right) <= options_.max_stereo_offset_s)) {
    VisualOdometryResult res = startResult(t_left, SensorKind::Stereo);
    std::ostringstream os;
    os << "unsynchronised stereo pair (|t_left - t_right| = " << std::abs(t_left - t_right)
       << " s > " << options_.max_stereo_offset_s << " s)";
    return reject(res, os.str());
  }
  return processStereo(t_left, left, right);
}

VisualOdometryResult VisualOdometry::processRgbd(double t, const cv::Mat& image,
                                                 const cv::Mat& depth) {
  const Clock::time_point t0 = Clock::now();
  VisualOdometryResult res = startResult(t, SensorKind::Rgbd);
  const std::string refused =
      admissionError(t, Mode::Rgbd, image, depth, "image and depth sizes differ");
  if (!refused.empty()) return reject(res, refused);
  cv::Mat mono, depth_m;
  std::string why;
  if (!toMono(image, &mono, &why)) return reject(res, "image: " + why);
  if (depth.type() == CV_32FC1) {
    depth_m = depth;
  } else if (depth.type() == CV_16UC1) {
    depth.convertTo(depth_m, CV_32F, 0.001);
  } else {
    return reject(res, "unsupported depth type " + cv::typeToString(depth.type()) +
                           " (expected 32FC1 metres or 16UC1 millimetres)");
  }
  const Clock::time_point t1 = Clock::now();
  const cv::Mat rect = rgbd_.camera().rectify(mono);
  res.timing.rectify_ms = msSince(t1);
  res = processFrame(t, rect, depth_m, res);
  res.timing.total_ms = msSince(t0);
  return res;
}

VisualOdometryResult VisualOdometry::processFrame(double t, const cv::Mat& rect,
                                                  const cv::Mat& second,
                                                  VisualOdometryResult res) {
  // Image quality; black/white and frozen frames are dropped with their figures filled.
  Clock::time_point tq = Clock::now();
  res.image_quality = quality_.analyze(rect);
  res.timing.quality_ms = msSince(tq);
  const ImageQuality& iq = res.image_quality;
  if (iq.uniform() || (options_.reject_frozen && iq.frozen)) {
    fillQuality(&res);
    res.measurement.quality.feature_count = 0;
    res.measurement.quality.tracked_count = 0;
    res.measurement.quality.coverage = 0.0;
    if (iq.black_share >= kRejectUniformShare) return reject(res, "black image");
    if (iq.saturated_share >= kRejectUniformShare) return reject(res, "saturated image");
    return reject(res, "frozen frame (identical to the previous image)");
  }

  // Tracking.
  Clock::time_point tt = Clock::now();
  const Pyramid pyr =
      buildPyramid(rect, options_.tracker.klt_window, options_.tracker.klt_levels);
  const FeatureTracker saved_tracker = tracker_;  // restored if this frame is dropped
  tracker_.track(pyr);
  res.timing.tracking_ms = msSince(tt);

  // Motion against the keyframe.
  bool need_keyframe = !has_keyframe_ || options_.frame_to_frame;
  last_outliers_.clear();
  if (has_keyframe_) {
    Clock::time_point tm = Clock::now();
    std::vector<Vec3> pts;
    std::vector<cv::Point2f> px;
    std::vector<std::int64_t> ids;
    std::vector<Mat3> covs;
    std::vector<Eigen::Vector2d> weak;
    for (const Track& tr : tracker_.tracks()) {
      const auto it = landmarks_.find(tr.id);
      if (it == landmarks_.end()) continue;
      pts.push_back(it->second.p_kf);
      covs.push_back(it->second.cov_kf);
      weak.push_back(it->second.weak_dir);
      px.push_back(tr.pt);
      ids.push_back(tr.id);
    }
    res.motion = estimator_.estimate(pts, px, K_, T_kf_prev_, &covs, &weak);
    const MotionEstimate& est = res.motion;
    if (est.well_conditioned) {
      std::vector<std::int64_t> outliers;
      for (std::size_t i = 0; i < ids.size(); ++i)
        if (!est.inliers[i]) {
          outliers.push_back(ids[i]);
          landmarks_.erase(ids[i]);
          last_outliers_.push_back(px[i]);
        }
      tracker_.remove(outliers);
    }
    const double dt = t - last_t_;
    if (est.well_conditioned) {
      const Pose3 T_prev_cur = T_kf_prev_.inverse() * est.T_ref_cur;
      const double rot = Eigen::AngleAxisd(T_prev_cur.linear()).angle();
      if (!T_prev_cur.matrix().allFinite() ||
          T_prev_cur.translation().norm() > options_.max_speed_mps * dt ||
          rot > options_.max_rotation_rate * dt) {
        res.reason = "implausible motion for the frame interval";
        need_keyframe = true;
      } else {
        res.measurement.valid = true;
        res.measurement.pose = T_body_rect_ * T_prev_cur * T_body_rect_.inverse();
        Vec6 d;
        d.head<3>().setConstant(std::sqrt(options_.covariance_scale_translation));
        d.tail<3>().setConstant(std::sqrt(options_.covariance_scale_rotation));
        res.measurement.covariance =
            d.asDiagonal() * transformCovariance(est.covariance, T_body_rect_) * d.asDiagonal();
        T_kf_prev_ = est.T_ref_cur;
      }
    } else {
      res.reason = "motion: " + est.reason;
      need_keyframe = true;
      // A degraded image (dark, glare, blur, no texture) that breaks tracking is dropped like a
      // bad input: tracks and keyframe stay, the next frame is registered against them.
      const bool degraded = iq.dark() || iq.glare() || iq.blurred() || iq.lowTexture();
      if (degraded && consecutive_drops_ < options_.max_dropped_frames) {
        res.timing.motion_ms = msSince(tm);
        fillQuality(&res);
        tracker_ = saved_tracker;
        ++consecutive_drops_;
        return reject(res, "frame dropped (degraded image): " + res.reason);
      }
    }
    res.timing.motion_ms = msSince(tm);
    if (!need_keyframe) {
      std::vector<cv::Point2f> at_kf, now;
      for (const Track& tr : tracker_.tracks()) {
        const auto it = landmarks_.find(tr.id);
        if (it == landmarks_.end()) continue;
        at_kf.push_back(it->second.px_kf);
        now.push_back(tr.pt);
      }
      const KeyframeDecision kd = selector_.decide(at_kf, now, keyframe_landmarks_, t - keyframe_t_);
      need_keyframe = kd.new_keyframe;
      res.keyframe_reason = kd.reason;
    }
  } else {
    res.reason = has_frame_ ? "no usable keyframe (too few triangulated features)"
                            : "first frame (keyframe initialised)";
  }

  if (need_keyframe && res.keyframe_reason.empty()) {
    res.keyframe_reason = !has_keyframe_ ? "no keyframe" : (options_.frame_to_frame ? "frame to frame" : "motion failed");
  }
  if (need_keyframe) makeKeyframe(t, rect, second, &res);
  const bool first = !has_frame_;
  has_frame_ = true;
  last_t_ = t;
  consecutive_drops_ = 0;
  res.accepted = true;
  res.landmark_count = static_cast<int>(landmarks_.size());
  res.median_depth_m = median_depth_;
  last_image_ = rect.clone();
  fillQuality(&res);
  if (res.measurement.valid) {
    res.measurement.quality.dropout_count = dropout_count_;
    dropout_count_ = 0;
  } else {
    if (!first) ++dropout_count_;  // initialising is not a dropout
    res.measurement.quality.dropout_count = dropout_count_;
  }
  return res;
}

void VisualOdometry::makeKeyframe(double t, const cv::Mat& rect, const cv::Mat& second,
                                  VisualOdometryResult* res) {
  Clock::time_point tt = Clock::now();
  tracker_.detect(rect);
  res->timing.tracking_ms += msSince(tt);
  Clock::time_point ts = Clock::now();
  const std::vector<Track>& tracks = tracker_.tracks();
  const std::vector<cv::Point2f> pts = tracker_.points();
  std::vector<DepthResult> depth;
  if (mode_ == Mode::Stereo) {
    const cv::Mat right_rect = rig_.right().rectify(second);
    // Disparity predicted for features that are landmarks of the old keyframe, when this
    // frame's pose against it is known (T_kf_prev_ was just updated to the current frame).
    std::vector<float> guess(tracks.size(), 0.f);
    if (res->measurement.valid) {
      const Pose3 T_cur_kf = T_kf_prev_.inverse();
      for (std::size_t i = 0; i < tracks.size(); ++i) {
        const auto it = landmarks_.find(tracks[i].id);
        if (it == landmarks_.end()) continue;
        const double z = (T_cur_kf * it->second.p_kf).z();
        if (z > 1e-3) guess[i] = static_cast<float>(K_.fx * rig_.baseline() / z);
      }
    }
    depth = matcher_.match(rect, right_rect, pts, K_, rig_.baseline(), guess);
  } else {
    const cv::Mat depth_rect = rgbd_.camera().rectify(second, cv::INTER_NEAREST);
    depth = matcher_.lookupDepth(depth_rect, pts, K_);
  }
  landmarks_.clear();
  std::vector<double> z;
  // The camera's last motion (against the old keyframe) in its own frame: the epipolar lines.
  const Vec3 v_cur = T_kf_prev_.linear().transpose() * T_kf_prev_.translation();
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    if (!depth[i].ok) continue;
    Landmark lm;
    // Stereo only: with RGB-D depth the weights cost more than they gave (test_visual_rgbd_sim_drift,
    // 320 px, depth noise 0.0015: 6.4 -> 8.6 % drift and 2 motion failures; stereo 1.9 -> 1.2 %).
    if (options_.straight_edge.enabled && mode_ == Mode::Stereo) {
      const Eigen::Vector2d hint = epipolarDirection(tracks[i].pt, v_cur, K_, options_.straight_edge.min_motion_m);
      lm.weak_dir = straightEdgeDirection(rect, tracks[i].pt, hint, options_.straight_edge);
    }
    lm.p_kf = depth[i].point;
    lm.px_kf = tracks[i].pt;
    lm.disparity = depth[i].disparity;
    lm.cov_kf = depth[i].covariance;
    landmarks_[tracks[i].id] = lm;
    z.push_back(lm.p_kf.z());
  }
  res->timing.stereo_ms = msSince(ts);
  keyframe_landmarks_ = static_cast<int>(landmarks_.size());
  median_depth_ = 0.0;
  if (!z.empty()) {
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    median_depth_ = z[z.size() / 2];
  }
  has_keyframe_ = keyframe_landmarks_ >= options_.min_keyframe_landmarks;
  keyframe_t_ = t;
  T_kf_prev_ = Pose3::Identity();
  res->keyframe = has_keyframe_;
}

void VisualOdometry::fillQuality(VisualOdometryResult* res) const {
  QualityFigures& q = res->measurement.quality;
  const ImageQuality& iq = res->image_quality;
  q.feature_count = static_cast<int>(tracker_.tracks().size());
  q.tracked_count = tracker_.trackedCount();
  const MotionEstimate& m = res->motion;
  q.inlier_ratio = m.solved ? m.inlier_ratio : (has_keyframe_ ? 0.0 : -1.0);
  q.residual_rms = m.solved ? m.residual_rms_px : -1.0;
  if (m.solved) {
    // Information in the body frame: (A cov A^T)^-1 = A^-T info A^-1.
    const Mat6 cov_b = transformCovariance(m.covariance, T_body_rect_);
    const Mat6 info_b = cov_b.ldlt().solve(Mat6::Identity());
    Eigen::SelfAdjointEigenSolver<Mat6> es(0.5 * (info_b + info_b.transpose()));
    for (int i = 0; i < 6; ++i) q.hessian_eigenvalues[i] = es.eigenvalues()(i);
    q.degeneracy = std::min(1.0, std::max(0.0, m.degeneracy));
    q.degenerate_direction = T_body_rect_.linear() * m.degenerate_direction;
  }
  q.entropy = iq.entropy_bits;
  q.illumination_mean = iq.mean;
  q.illumination_change = iq.mean_change;
  q.blur = iq.blur;
  q.coverage = featureCoverage(tracker_.points(), cv::Size(K_.width, K_.height),
                               options_.tracker.grid_rows, options_.tracker.grid_cols);
  q.frozen = iq.frozen;
  q.saturated_share = iq.saturated_share;
}

cv::Mat VisualOdometry::drawTracks() const {
  if (last_image_.empty()) return cv::Mat();
  cv::Mat out;
  cv::cvtColor(last_image_, out, cv::COLOR_GRAY2BGR);
  for (const Track& tr : tracker_.tracks()) {
    const bool lm = landmarks_.count(tr.id) > 0;
    if (tr.age > 0) cv::line(out, tr.prev_pt, tr.pt, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
    cv::circle(out, tr.pt, 3, lm ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 128, 0), 1,
               cv::LINE_AA);
  }
  for (const cv::Point2f& p : last_outliers_) {
    cv::line(out, p - cv::Point2f(3, 3), p + cv::Point2f(3, 3), cv::Scalar(0, 0, 255), 1);
    cv::line(out, p - cv::Point2f(3, -3), p + cv::Point2f(3, -3), cv::Scalar(0, 0, 255), 1);
  }
  std::ostringstream os;
  os << "features " << tracker_.tracks().size() << "  landmarks " << landmarks_.size();
  cv::putText(out, os.str(), cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
  return out;
}

}  // namespace visual
}  // namespace core
}  // namespace dynamic_fusion_slam
