/**
 * @file visual_frontend_nodelet.cpp
 * @brief Thin ROS shell around core::visual::VisualOdometry: stereo pairs (or RGB-D frames)
 * with their camera_info in, dynamic_fusion_slam/SensorMeasurement on `measurements` out, a
 * lazy debug image `visual/debug_image` and /diagnostics (rate, quality figures, drops per
 * reason).
 *
 * Inputs (remap them): stereo/left/image_raw, stereo/right/image_raw, stereo/left/camera_info,
 * stereo/right/camera_info; or rgbd/image, rgbd/depth, rgbd/camera_info. The camera model is
 * built from the first valid camera_info (pair): rectified (R, P set as the ROS stereo pipeline
 * publishes them) or raw with distortion; a stereo pair whose right P carries no baseline is
 * rectified with the left->right transform from TF. T_base_camera comes from TF (/tf_static).
 * Bad input (encoding, sizes, camera_info, unsynchronised pairs, black/saturated/frozen
 * frames, stamps out of order) costs the frame only: throttled warning, a diagnostics key
 * `drop_<reason>`, state kept.
 */
#include "dynamic_fusion_slam/ros/conversions.h"
#include "dynamic_fusion_slam/ros/drop_reporter.h"
#include "dynamic_fusion_slam/ros/visual_conversions.h"
#include "dynamic_fusion_slam/ros/visual_parameters.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <dynamic_fusion_slam/SensorMeasurement.h>
#include <dynamic_fusion_slam/VisualConfig.h>
#include <dynamic_reconfigure/server.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <boost/make_shared.hpp>

#include <map>
#include <memory>
#include <mutex>

namespace dynamic_fusion_slam {

namespace {
using Image = sensor_msgs::Image;
using ExactPolicy = message_filters::sync_policies::ExactTime<Image, Image>;
using ApproxPolicy = message_filters::sync_policies::ApproximateTime<Image, Image>;

/// Diagnostics key of a core rejection reason.
std::string dropKey(const std::string& reason) {
  return dropKeyOf(reason, {
      {"stamp", "timestamp"},        {"unsynchronised", "unsynchronised"},
      {"sizes differ", "size_mismatch"}, {"calibration", "size_mismatch"},
      {"size", "size_mismatch"},     {"black image", "black"},
      {"saturated image", "saturated"}, {"frozen", "frozen"},
      {"degraded", "degraded"},      {"type", "encoding"},
      {"empty", "size_mismatch"},    {"camera model", "camera_info"}});
}
}  // namespace

class VisualFrontendNodelet : public nodelet::Nodelet {
 public:
  VisualFrontendNodelet() = default;

 private:
  void onInit() override;
  void stereoCb(const Image::ConstPtr& left, const Image::ConstPtr& right);
  void rgbdCb(const Image::ConstPtr& image, const Image::ConstPtr& depth);
  void leftInfoCb(const sensor_msgs::CameraInfo::ConstPtr& msg) { info_[0] = msg; }
  void rightInfoCb(const sensor_msgs::CameraInfo::ConstPtr& msg) { info_[1] = msg; }
  /// ExactTime gave up on an incomplete pair (the partner with the same stamp never came).
  void unpairedCb(const Image::ConstPtr& a, const Image::ConstPtr& b);
  void reconfigureCb(dynamic_fusion_slam::VisualConfig& config, uint32_t level);
  void timerCb(const ros::TimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  /// Builds the camera model and the front-end once camera_info and TF are there.
  bool ensureConfigured(const std::string& image_frame);
  bool lookup(const std::string& target, const std::string& source, core::Pose3* T,
              std::string* why);
  /// Common part of both modes: stamps, running the core, publishing.
  void handle(const std_msgs::Header& header, const core::visual::VisualOdometryResult& r);
  void drop(const std::string& key, const std::string& why);

  VisualNodeletOptions options_;
  core::visual::VisualOdometryOptions vo_options_;
  std::unique_ptr<core::visual::VisualOdometry> vo_;
  VisualCameraSetup setup_;  ///< camera_info + TF, kept for rebuilds after a reconfigure
  bool camera_ready_ = false;
  bool rebuild_ = false;
  std::mutex mutex_;  // reconfigure vs data callbacks (normally the same single thread)

  ros::Publisher meas_pub_, debug_pub_;
  ros::Subscriber info_sub_[2];
  message_filters::Subscriber<Image> image_sub_[2];
  std::unique_ptr<message_filters::Synchronizer<ExactPolicy>> exact_sync_;
  std::unique_ptr<message_filters::Synchronizer<ApproxPolicy>> approx_sync_;
  std::unique_ptr<dynamic_reconfigure::Server<dynamic_fusion_slam::VisualConfig>> reconfigure_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<diagnostic_updater::FrequencyStatus> freq_;
  double freq_min_ = 10.0, freq_max_ = 30.0;
  ros::Timer timer_;

  sensor_msgs::CameraInfo::ConstPtr info_[2];
  long frames_ = 0, published_ = 0, valid_ = 0;
  ros::Time last_stamp_;
  core::visual::VisualOdometryResult last_;
  DropReporter drops_;
};

void VisualFrontendNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
  updater_->setHardwareID("dynamic_fusion_slam_visual");
  const std::string err = loadVisualOptions(pnh, options_);
  if (!err.empty()) {
    NODELET_FATAL("visual: invalid parameters, not starting: %s", err.c_str());
    updater_->add("parameters", [err](diagnostic_updater::DiagnosticStatusWrapper& s) {
      s.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters: " + err);
    });
    timer_ = pnh.createTimer(ros::Duration(1.0), &VisualFrontendNodelet::timerCb, this);
    return;
  }
  const bool stereo = options_.mode == VisualNodeletOptions::Mode::Stereo;
  vo_options_.sensor_id = options_.sensor_id;
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  reconfigure_ =
      std::make_unique<dynamic_reconfigure::Server<dynamic_fusion_slam::VisualConfig>>(pnh);
  reconfigure_->setCallback(boost::bind(&VisualFrontendNodelet::reconfigureCb, this,
                                        boost::placeholders::_1, boost::placeholders::_2));
  const std::string opt_err = vo_options_.validate();
  if (!opt_err.empty()) {
    NODELET_FATAL("visual: invalid tunables, not starting: %s", opt_err.c_str());
    return;
  }

  meas_pub_ = nh.advertise<dynamic_fusion_slam::SensorMeasurement>("measurements", 50);
  debug_pub_ = nh.advertise<Image>("visual/debug_image", 2);  // drawn only when subscribed

  freq_min_ = options_.expected_rate * (1.0 - options_.rate_tolerance);
  freq_max_ = options_.expected_rate * (1.0 + options_.rate_tolerance);
  freq_ = std::make_unique<diagnostic_updater::FrequencyStatus>(
      diagnostic_updater::FrequencyStatusParam(&freq_min_, &freq_max_, 0.0, 10),
      "measurement rate");
  updater_->add(*freq_);
  updater_->add("visual front-end", this, &VisualFrontendNodelet::diagnose);

  const int q = options_.queue_size;
  const std::string a = stereo ? "stereo/left/image_raw" : "rgbd/image";
  const std::string b = stereo ? "stereo/right/image_raw" : "rgbd/depth";
  image_sub_[0].subscribe(nh, a, q);
  image_sub_[1].subscribe(nh, b, q);
  if (options_.sync == VisualNodeletOptions::Sync::Exact) {
    exact_sync_ = std::make_unique<message_filters::Synchronizer<ExactPolicy>>(
        ExactPolicy(q), image_sub_[0], image_sub_[1]);
    if (stereo) exact_sync_->registerCallback(&VisualFrontendNodelet::stereoCb, this);
    else exact_sync_->registerCallback(&VisualFrontendNodelet::rgbdCb, this);
    exact_sync_->registerDropCallback(boost::bind(&VisualFrontendNodelet::unpairedCb, this,
                                                  boost::placeholders::_1,
                                                  boost::placeholders::_2));
  } else {
    approx_sync_ = std::make_unique<message_filters::Synchronizer<ApproxPolicy>>(
        ApproxPolicy(q), image_sub_[0], image_sub_[1]);
    if (stereo) approx_sync_->registerCallback(&VisualFrontendNodelet::stereoCb, this);
    else approx_sync_->registerCallback(&VisualFrontendNodelet::rgbdCb, this);
  }
  if (stereo) {
    info_sub_[0] = nh.subscribe("stereo/left/camera_info", 5, &VisualFrontendNodelet::leftInfoCb, this);
    info_sub_[1] = nh.subscribe("stereo/right/camera_info", 5, &VisualFrontendNodelet::rightInfoCb, this);
  } else {
    info_sub_[0] = nh.subscribe("rgbd/camera_info", 5, &VisualFrontendNodelet::leftInfoCb, this);
  }
  timer_ = pnh.createTimer(ros::Duration(0.5), &VisualFrontendNodelet::timerCb, this);
  NODELET_INFO("visual: %s front-end '%s', %s sync, queue %d, body frame %s",
               stereo ? "stereo" : "rgbd", options_.sensor_id.c_str(),
               options_.sync == VisualNodeletOptions::Sync::Exact ? "exact" : "approximate", q,
               options_.base_frame.c_str());
}

void VisualFrontendNodelet::reconfigureCb(dynamic_fusion_slam::VisualConfig& config, uint32_t) {
  cleanVisualConfig(config);
  core::visual::VisualOdometryOptions o = vo_options_;
  applyVisualConfig(config, o);
  const std::string err = o.validate();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!err.empty()) {
    NODELET_ERROR("visual: reconfigure refused (%s); keeping the previous tunables", err.c_str());
    return;
  }
  vo_options_ = o;
  rebuild_ = static_cast<bool>(vo_);  // the next frame re-creates the front-end
}

void VisualFrontendNodelet::drop(const std::string& key, const std::string& why) {
  drops_.add(key, why);
  NODELET_WARN_THROTTLE(options_.warn_throttle, "visual: frame dropped (%s): %s", key.c_str(),
                        why.c_str());
}

bool VisualFrontendNodelet::lookup(const std::string& target, const std::string& source,
                                   core::Pose3* T, std::string* why) {
  try {
    const auto tf = tf_buffer_->lookupTransform(target, source, ros::Time(0),
                                                ros::Duration(options_.tf_timeout));
    *T = conversions::fromMsg(tf.transform);
    return true;
  } catch (const tf2::TransformException& e) {
    *why = "no transform " + target + " <- " + source + ": " + e.what();
    return false;
  }
}

bool VisualFrontendNodelet::ensureConfigured(const std::string& image_frame) {
  if (camera_ready_ && !rebuild_) return true;
  const bool stereo = options_.mode == VisualNodeletOptions::Mode::Stereo;
  if (!camera_ready_) {
    if (!info_[0] || (stereo && !info_[1])) {
      drop("camera_info", "no camera_info received yet");
      return false;
    }
    core::visual::CameraCalibration c[2];
    for (int i = 0; i < (stereo ? 2 : 1); ++i) {
      const std::string e = conversions::calibrationFromMsg(*info_[i], &c[i]);
      if (!e.empty()) {
        // Kept (and reported with every frame) until a new camera_info replaces it.
        drop("camera_info", std::string(i == 0 ? "left" : "right") + " camera_info: " + e);
        return false;
      }
    }
    const std::string frame = !options_.camera_frame.empty() ? options_.camera_frame
                              : !image_frame.empty()         ? image_frame
                                                             : info_[0]->header.frame_id;
    VisualCameraSetup setup;
    setup.rgbd = !stereo;
    setup.left = c[0];
    setup.right = c[1];
    std::string why;
    if (!lookup(options_.base_frame, frame, &setup.T_base_camera, &why)) {
      drop("tf", why);
      return false;
    }
    if (stereo && info_[1]->P[3] == 0.0) {
      // No baseline in the right P: raw calibrations, the rig from TF.
      if (!lookup(info_[1]->header.frame_id, frame, &setup.T_right_left, &why)) {
        drop("tf", "right P has no baseline and " + why);
        return false;
      }
      setup.have_T_right_left = true;
    }
    setup_ = setup;
    camera_ready_ = true;
    NODELET_INFO("visual: camera model from camera_info (%dx%d), camera frame %s",
                 c[0].width, c[0].height, frame.c_str());
  }
  std::string why;
  vo_ = makeVisualOdometry(setup_, vo_options_, &why, options_.min_depth, options_.max_depth);
  rebuild_ = false;
  if (!vo_) {
    drop("camera_info", "unusable camera model: " + why);
    camera_ready_ = false;
    return false;
  }
  return true;
}

void VisualFrontendNodelet::stereoCb(const Image::ConstPtr& left, const Image::ConstPtr& right) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++frames_;
  if (!last_stamp_.isZero() && left->header.stamp <= last_stamp_) {
    drop("timestamp", "stamp not after the last frame's");
    return;
  }
  std::string why;
  const auto l = conversions::monoImage(left, &why);
  if (!l) return drop(dropKey(why) == "size_mismatch" ? "size_mismatch" : "encoding", "left " + why);
  const auto r = conversions::monoImage(right, &why);
  if (!r) return drop(dropKey(why) == "size_mismatch" ? "size_mismatch" : "encoding", "right " + why);
  if (l->image.size() != r->image.size()) return drop("size_mismatch", "left and right sizes differ");
  if (!ensureConfigured(left->header.frame_id)) return;
  handle(left->header, vo_->processStereo(conversions::toSec(left->header.stamp),
                                          conversions::toSec(right->header.stamp), l->image,
                                          r->image));
}

void VisualFrontendNodelet::rgbdCb(const Image::ConstPtr& image, const Image::ConstPtr& depth) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++frames_;
  if (!last_stamp_.isZero() && image->header.stamp <= last_stamp_) {
    drop("timestamp", "stamp not after the last frame's");
    return;
  }
  std::string why;
  const auto im = conversions::monoImage(image, &why);
  if (!im) return drop(dropKey(why) == "size_mismatch" ? "size_mismatch" : "encoding", "image " + why);
  const auto d = conversions::depthImage(depth, &why);
  if (!d) return drop(dropKey(why) == "size_mismatch" ? "size_mismatch" : "encoding", "depth " + why);
  if (im->image.size() != d->image.size()) return drop("size_mismatch", "image and depth sizes differ");
  if (!ensureConfigured(image->header.frame_id)) return;
  handle(image->header, vo_->processRgbd(conversions::toSec(image->header.stamp), im->image, d->image));
}

void VisualFrontendNodelet::handle(const std_msgs::Header& header,
                                   const core::visual::VisualOdometryResult& r) {
  last_ = r;
  if (!r.accepted) drop(dropKey(r.reason), r.reason);
  else last_stamp_ = header.stamp;
  const core::SensorMeasurement& m = r.measurement;
  const bool finite = m.pose.matrix().allFinite() && m.covariance.allFinite();
  if (m.valid && !finite) {
    drop("non_finite", "front-end produced a non-finite measurement");
    return;
  }
  if (m.valid || (options_.publish_invalid && r.accepted)) {
    auto msg = boost::make_shared<dynamic_fusion_slam::SensorMeasurement>(
        conversions::toMsg(m, options_.base_frame));
    msg->header.stamp = header.stamp;
    meas_pub_.publish(msg);  // never touched after this
    ++published_;
    if (m.valid) {
      ++valid_;
      freq_->tick();
    }
  }
  if (debug_pub_.getNumSubscribers() > 0) {
    const cv::Mat img = vo_->drawTracks();
    if (!img.empty()) {
      std_msgs::Header h = header;
      debug_pub_.publish(cv_bridge::CvImage(h, sensor_msgs::image_encodings::BGR8, img).toImageMsg());
    }
  }
  updater_->update();
}

void VisualFrontendNodelet::unpairedCb(const Image::ConstPtr& a, const Image::ConstPtr& b) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (a && b) return;  // a complete pair is never dropped unless superseded
  drop("unsynchronised", std::string(a ? "left/image" : "right/depth") +
                             " image without a partner of the same stamp (exact sync)");
}

void VisualFrontendNodelet::timerCb(const ros::TimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  updater_->update();
}

void VisualFrontendNodelet::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const core::QualityFigures& q = last_.measurement.quality;
  const auto& iq = last_.image_quality;
  if (!vo_) stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "waiting for camera_info / TF");
  else if (last_.measurement.valid) stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "tracking");
  else stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no valid motion: " + last_.reason);
  stat.add("sensor_id", options_.sensor_id);
  stat.addf("frames", "%ld", frames_);
  stat.addf("published", "%ld", published_);
  stat.addf("valid", "%ld", valid_);
  stat.addf("feature_count", "%d", q.feature_count);
  stat.addf("tracked_count", "%d", q.tracked_count);
  stat.addf("inlier_ratio", "%.3f", q.inlier_ratio);
  stat.addf("residual_rms_px", "%.3f", q.residual_rms);
  stat.addf("coverage", "%.3f", q.coverage);
  stat.addf("entropy_bits", "%.3f", q.entropy);
  stat.addf("illumination_mean", "%.1f", q.illumination_mean);
  stat.addf("illumination_change", "%.1f", q.illumination_change);
  stat.addf("blur", "%.1f", q.blur);
  stat.addf("saturated_share", "%.3f", iq.saturated_share);
  stat.add("frozen", q.frozen ? "true" : "false");
  stat.addf("dropout_count", "%d", q.dropout_count);
  stat.addf("landmarks", "%d", last_.landmark_count);
  stat.addf("median_depth_m", "%.2f", last_.median_depth_m);
  stat.addf("frame_ms", "%.2f", last_.timing.total_ms);
  drops_.report(stat, "frames dropped");
}

}  // namespace dynamic_fusion_slam

PLUGINLIB_EXPORT_CLASS(dynamic_fusion_slam::VisualFrontendNodelet, nodelet::Nodelet)
