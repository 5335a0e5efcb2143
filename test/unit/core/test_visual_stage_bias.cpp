// Which stage of the stereo front-end makes the corridor's axial step-scale bias: four copies of
// the front-end's loop (VisualOdometry::processFrame: KLT tracking, keyframe stereo, PnP +
// refinement, keyframe selection) on the same simulator frames, each stage fed either its real
// input or the truth:
//   tracks: the real tracker's, or (exact) the same surviving features at the projection of the
//           point seen at their birth pixel (FAST, integer) with the rendered depth;
//   depth:  the stereo matcher's, or (exact) the rendered depth at the keyframe pixel (bilinear
//           inverse depth) for the matches the matcher accepted.
// Printed per stage: the summed forward (optical z) step against the truth, the per-step mean
// rotation error (pitch = about the camera x axis) with its standard error, and the tracked
// pixels against the projection of the keyframe pixel's true point ("flow scale": sum e.f / sum
// f.f, e the tracking error, f the true flow since the keyframe) by surface; the frame-to-frame
// steps of the keyframe's landmarks and of the other tracks. A second test tracks fresh FAST
// features over one frame into the rendered next image and into the previous image warped
// exactly (rendered depth) into the next view: the tracker's response to the geometry alone.
//
// Measured (corridor, 20 s; forward scale error of the summed steps, pitch per step [deg]):
//   seed                       37               101              202
//   real tracks, real depth    +1.63 % -0.0011  +2.93 % -0.0046  +2.57 % -0.0045 (se 0.0011-13)
//   real tracks, exact depth   +1.08 % +0.0007  +2.26 % -0.0025  +2.52 % -0.0042
//   exact tracks, real depth   -0.35 % -0.0005  +0.29 % -0.0009  -0.10 % -0.0012 (se 0.0003-4)
//   exact tracks, exact depth  -0.01 % +0.0000  -0.01 % +0.0000  -0.02 % +0.0000
// (VisualOdometry itself: +1.64 / +2.97 / +2.61 %.) The tracks make the bias, axial and pitch;
// the estimator with exact inputs is unbiased; the stereo depth adds to it only together with
// the real tracks. Which tracks (seed 101, 15 s, this test): the landmarks whose point lies
// within 2 cm of a wall-floor or wall-ceiling line, 23 % of the inlier observations, are tracked
// +4.2 % too far (floor +0.25 %, walls +0.25 %, ceiling +0.33 %); the faces on both sides of a
// concave crease are nearer than the crease and move faster, and the translation-only KLT
// window over both follows their mean flow along the line (the line runs to the focus of
// expansion, so along it the edge itself fixes nothing). Without the landmarks within 6 cm of a
// crease (taken from the truth) the same loop gives +0.13 % instead of +2.90 % (2 cm: +1.00 %),
// but 269 keyframes instead of 123 (the corridor has few landmarks besides). The tracks the
// stereo matcher gave no depth are too short (-0.4..-0.6 %): the tracker's average over all its
// features is unbiased (second test: -0.04 % into the warped image, -0.18 % into the rendered one;
// floor features with stereo depth +0.9 % into the rendered image, -0.03 % into the warped one:
// view-dependent appearance, specular off +1.04 -> +0.74 % with the floor classified by normal).
// Tried without effect over the seeds (37 / 101 / 202): KLT window 11 +0.72 / +2.35 / +2.97 %
// (15: +1.63 / +2.93 / +2.57; 9: +0.78 and 21: +1.74 on seed 37), epsilon 0.001 with 50
// iterations +1.84 % on seed 37, one pyramid level +1.30 %; a structure-tensor eigenvalue ratio
// test at detection (min/max >= 0.1 / 0.25: +3.67 / +2.27 % on seed 101, 15 s; the crease
// features have texture beside the line and pass it); a stereo kink test at the keyframe (no
// landmark where the disparities 7 px either side, along u or v, exceed twice the centre's by
// more than 0.3 / 0.8 px: +2.04 / +3.06 %, the crease landmarks mostly kept: the matches are too
// noisy for it); keeping the motion estimate's outliers in the tracker +3.49 % (seed 101, 15 s).
// The fix (straight_edge.h, MotionEstimator weak directions): a landmark whose keyframe pixel has
// a long straight intensity step (+-30 px) along its epipolar line (from the last motion) within
// 4.5 px and 4 deg keeps its pixel, but the residual component along the edge is weighted 0.05 in
// the refinement. Harness stages (seed 101, 15 s; detector at min_t 6 / contrast 4): weight 0.2
// +1.40 %, 0.05 +0.81 %, 0.01 +0.61 %; the same weights on the landmarks within 4 cm of a crease
// (truth) +0.74 / +0.63 / +1.25 %: single runs scatter by ~0.4 %. The detector flags 72 % of the
// crease landmarks and 22 % of the others (min_t 4 / contrast 3: 89 % and 39 %).
// VisualOdometry itself, 20 s, seeds 101 / 202 / 37 (third test; without: +2.97 / +2.61 / +1.6 %):
//   weight 0.05, min_t 6, contrast 4:           +1.10 / +0.86 / +0.39 %
//   weight 0.02                                 +1.13 / +0.86 / +0.43 %
//   weight 0.02, 8 deg                          +0.88 / +0.31 / -0.21 %
//   weight 0.05, min_t 4, contrast 3 (default)  +0.47 / +0.21 / -0.39 %, keyframes 186 / 244 / 251
//                                               (without 190 / 253 / 251)
//   weight 0.02, 8 deg, min_t 4, contrast 3     +0.09 / -0.10 / -0.86 %
// (VisualOdometry figures: test_visual_frontend_scale.cpp.) The default costs elsewhere (20 s, scenario seeds): indoor_hall -0.41 -> -0.67 %, outdoor_park
// -0.14 -> -0.20 %, keyframes unchanged (41, 78); with min_t 6 / contrast 4 indoor_hall -0.52 %:
// the texture false positives (test_visual_straight_edge) cost there. Block-wise sign consistency
// along the line (6 blocks) cut them but lost half the crease landmarks; the side test
// (min_side_t 4: the step against the slope 3 px beside it, which ramps of shading and
// low-frequency texture share) keeps most: this harness (seed 101, 15 s) flags 78 % of the crease
// landmarks and 26 % of the others (before 89 / 39 %), edge-weights stage +0.39 % (before +1.18 %).
// VisualOdometry 20 s: corridor 101 / 202 / 37 +1.64 / +1.01 / -0.41 % (single runs scatter by
// ~0.7 %; seeds 5-8 +0.71 / +0.41 / +0.10 / -0.50 %), indoor_hall seeds 11 / 12 / 13 -0.49 / -0.53
// / -0.24 % (without -0.41 / -0.63 / -0.21), outdoor_park 23 / 24 / 25 -0.10 / -0.30 / -0.60 %
// (without -0.14 / -0.26 / -0.49).
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/sim/simulator.h"
#include "dynamic_fusion_slam/core/visual/feature_tracker.h"
#include "dynamic_fusion_slam/core/visual/keyframe_selector.h"
#include "dynamic_fusion_slam/core/visual/motion_estimator.h"
#include "dynamic_fusion_slam/core/visual/stereo_matcher.h"
#include "dynamic_fusion_slam/core/visual/straight_edge.h"
#include "dynamic_fusion_slam/core/visual/visual_odometry.h"
#include "test_stereo_scenario.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

using namespace dynamic_fusion_slam::core;
using namespace dynamic_fusion_slam::core::sim;
namespace v = dynamic_fusion_slam::core::visual;
using dynamic_fusion_slam::test::pinholeOf;

namespace {

/// Inverse depth at the sub-pixel (x, y), bilinear; false on a depth jump (> 10 %) or outside.
bool invDepthAt(const cv::Mat& depth, double x, double y, double* inv_z) {
  const int u0 = static_cast<int>(std::floor(x)), v0 = static_cast<int>(std::floor(y));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= depth.cols || v0 + 1 >= depth.rows) return false;
  double w[2][2];
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) {
      const float z = depth.at<float>(v0 + r, u0 + c);
      if (!std::isfinite(z) || z <= 0.f) return false;
      w[r][c] = 1.0 / z;
    }
  const double lo = std::min(std::min(w[0][0], w[0][1]), std::min(w[1][0], w[1][1]));
  const double hi = std::max(std::max(w[0][0], w[0][1]), std::max(w[1][0], w[1][1]));
  if (hi - lo > 0.1 * lo) return false;
  const double fx = x - u0, fy = y - v0;
  *inv_z = (1 - fy) * ((1 - fx) * w[0][0] + fx * w[0][1]) + fy * ((1 - fx) * w[1][0] + fx * w[1][1]);
  return true;
}

/// Sum e.f / sum f.f of a group of tracking errors e against true flows f.
struct FlowScale {
  double ef = 0.0, ff = 0.0;
  int n = 0;
  void add(const cv::Point2f& e, const cv::Point2f& f) {
    ef += e.dot(f);
    ff += f.dot(f);
    ++n;
  }
  double percent() const { return ff > 0.0 ? 100.0 * ef / ff : 0.0; }
};

/// Surface of a world point of the corridor (floor z = 0, ceiling z = 3, walls |y| = 1.5).
enum Surface { kFloor = 0, kCeiling, kWall, kCrease, kOther, kSurfaces };
const char* const kSurfaceName[kSurfaces] = {"floor", "ceiling", "wall", "crease (2 cm)", "other"};
/// Within @p m of two faces: the wall-floor and wall-ceiling lines.
bool onCrease(const Vec3& p_w, double m) {
  return (p_w.z() < m) + (p_w.z() > 3.0 - m) + (std::abs(std::abs(p_w.y()) - 1.5) < m) > 1;
}
Surface surfaceOf(const Vec3& p_w) {
  const bool floor = p_w.z() < 0.02, ceiling = p_w.z() > 2.98;
  const bool wall = std::abs(std::abs(p_w.y()) - 1.5) < 0.02;
  if (floor + ceiling + wall == 0) return kOther;
  if (floor + ceiling + wall > 1) return kCrease;
  return floor ? kFloor : (ceiling ? kCeiling : kWall);
}

struct StageFigures {
  int steps = 0, keyframes = 0;
  double est_fwd = 0.0, true_fwd = 0.0;
  Vec6 mean_err = Vec6::Zero(), sq_err = Vec6::Zero();
  FlowScale since_kf, surface[kSurfaces], first_step_landmarks, landmark_steps, other_steps;
  int edge_table[2][2] = {{0, 0}, {0, 0}};  ///< [on a crease (truth)][on a straight edge (test)]
  double scalePercent() const { return 100.0 * (est_fwd / true_fwd - 1.0); }
  double pitchDeg() const { return mean_err(3) / std::max(1, steps) * 180.0 / M_PI; }
  double pitchSeDeg() const {
    const double n = std::max(1, steps), m = mean_err(3) / n;
    return std::sqrt(std::max(0.0, sq_err(3) / n - m * m) / n) * 180.0 / M_PI;
  }
};

/// One copy of the front-end's loop with the tracks and / or the depth replaced by the truth.
class Stage {
 public:
  Stage(const Simulator& sim, bool exact_tracks, bool exact_depth)
      : sim_(sim), exact_tracks_(exact_tracks), exact_depth_(exact_depth), K_(pinholeOf(sim.rig().camera)),
        baseline_(sim.rig().camera.baseline) {}
  /// Landmarks whose true point lies within @p m of two of the corridor's faces (a crease) are
  /// not made (0: all kept).
  void dropCreaseLandmarks(double m) { crease_margin_m_ = m; }
  /// Landmarks on a straight edge along their epipolar line get that direction down-weighted.
  /// (@p from_truth: those within 4 cm of a crease instead, for measurement only.)
  void useEdgeWeights(bool from_truth = false) {
    edge_weights_ = true;
    edge_truth_ = from_truth;
    const char* t = std::getenv("DFS_STAGE_EDGE_T");
    const char* c = std::getenv("DFS_STAGE_EDGE_CONTRAST");
    const char* w = std::getenv("DFS_STAGE_EDGE_WEIGHT");
    if (t != nullptr) edge_options_.min_t = std::atof(t);
    if (c != nullptr) edge_options_.min_contrast = std::atof(c);
    if (w != nullptr) {
      v::MotionEstimatorOptions mo;
      mo.weak_direction_weight = std::atof(w);
      estimator_ = v::MotionEstimator(mo);
    }
  }

  std::string name() const {
    return std::string(exact_tracks_ ? "exact" : "real") + " tracks, " + (exact_depth_ ? "exact" : "real") + " depth" +
           (crease_margin_m_ > 0.0 ? ", no crease" : "") + (edge_weights_ ? (edge_truth_ ? ", crease weights" : ", edge weights") : "");
  }

  void frame(const StereoFrame& f) {
    const v::FeatureTrackerOptions& to = tracker_.options();
    std::unordered_map<std::int64_t, cv::Point2f> before;
    for (const v::Track& t : tracker_.tracks()) before[t.id] = t.pt;
    tracker_.track(v::buildPyramid(f.left, to.klt_window, to.klt_levels));
    const Pose3 T_w_c = cameraPose(f.stamp);
    if (!exact_tracks_ && !prev_depth_.empty()) frameSteps(before, T_w_c.inverse() * cameraPose(last_t_));
    prev_depth_ = f.left_depth.clone();
    // The positions the motion estimate sees.
    std::unordered_map<std::int64_t, cv::Point2f> pos;
    for (const v::Track& tr : tracker_.tracks()) {
      if (!exact_tracks_) {
        pos[tr.id] = tr.pt;
        continue;
      }
      const auto it = birth_.find(tr.id);
      if (it == birth_.end()) continue;
      const Vec3 pc = T_w_c.inverse() * it->second;
      if (pc.z() < 0.1) continue;
      const cv::Point2d p = K_.project(pc);
      const cv::Point2f pf(static_cast<float>(p.x), static_cast<float>(p.y));
      if (K_.contains(pf, static_cast<float>(to.border_px))) pos[tr.id] = pf;
    }
    bool need_keyframe = !has_keyframe_;
    if (has_keyframe_) need_keyframe = !registerFrame(f, T_w_c, pos);
    ++steps_since_keyframe_;
    if (need_keyframe) makeKeyframe(f, T_w_c, &pos);
    last_t_ = f.stamp;
  }

  StageFigures figures;

 private:
  struct Landmark {
    Vec3 p = Vec3::Zero();  ///< keyframe camera frame [m]
    cv::Point2f px;
    Mat3 cov = Mat3::Zero();
    Eigen::Vector2d weak = Eigen::Vector2d::Zero();
  };

  Pose3 cameraPose(double t) const { return sim_.trajectory().pose(t) * sim_.rig().T_base_camera; }

  /// Every track's step from the last frame (its position there, rendered depth) to this one.
  void frameSteps(const std::unordered_map<std::int64_t, cv::Point2f>& before, const Pose3& T_cur_prev) {
    for (const v::Track& t : tracker_.tracks()) {
      const auto it = before.find(t.id);
      double iz = 0.0;
      if (it == before.end() || !invDepthAt(prev_depth_, it->second.x, it->second.y, &iz)) continue;
      const cv::Point2d q = K_.project(T_cur_prev * K_.backProject(it->second.x, it->second.y, 1.0 / iz));
      const cv::Point2f expect(static_cast<float>(q.x), static_cast<float>(q.y));
      const cv::Point2f flow = expect - it->second, err = t.pt - expect;
      if (flow.dot(flow) < 1e-6 || err.dot(err) > 4.0) continue;
      if (landmarks_.count(t.id) == 0) {
        figures.other_steps.add(err, flow);
      } else {
        figures.landmark_steps.add(err, flow);
        if (steps_since_keyframe_ == 0) figures.first_step_landmarks.add(err, flow);
      }
    }
  }

  /// Motion against the keyframe as VisualOdometry does it; false when it failed.
  bool registerFrame(const StereoFrame& f, const Pose3& T_w_c,
                     const std::unordered_map<std::int64_t, cv::Point2f>& pos) {
    std::vector<Vec3> pts;
    std::vector<cv::Point2f> px;
    std::vector<std::int64_t> ids;
    std::vector<Mat3> covs;
    std::vector<Eigen::Vector2d> weak;
    for (const v::Track& tr : tracker_.tracks()) {
      const auto it = landmarks_.find(tr.id);
      const auto jt = pos.find(tr.id);
      if (it == landmarks_.end() || jt == pos.end()) continue;
      pts.push_back(it->second.p);
      covs.push_back(it->second.cov);
      weak.push_back(it->second.weak);
      px.push_back(jt->second);
      ids.push_back(tr.id);
    }
    const v::MotionEstimate est = estimator_.estimate(pts, px, K_, T_kf_prev_, &covs, edge_weights_ ? &weak : nullptr);
    if (!est.well_conditioned) return false;
    std::vector<std::int64_t> outliers;
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (!est.inliers[i]) {
        outliers.push_back(ids[i]);
        landmarks_.erase(ids[i]);
      }
    tracker_.remove(outliers);
    const Pose3 T_prev_cur = T_kf_prev_.inverse() * est.T_ref_cur;
    const Pose3 truth = cameraPose(last_t_).inverse() * T_w_c;
    ++figures.steps;
    figures.est_fwd += T_prev_cur.translation().z();
    figures.true_fwd += truth.translation().z();
    const Pose3 E = T_prev_cur.inverse() * truth;
    Vec6 e;
    e.head<3>() = E.translation();
    e.tail<3>() = logSO3(E.linear());
    figures.mean_err += e;
    figures.sq_err += e.cwiseAbs2();
    T_kf_prev_ = est.T_ref_cur;
    // The inliers' tracked pixels against the projection of the keyframe pixel's true point.
    const Pose3 T_cur_kf = T_w_c.inverse() * T_w_kf_;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const auto it = kf_truth_.find(ids[i]);
      if (!est.inliers[i] || it == kf_truth_.end()) continue;
      const cv::Point2d q = K_.project(T_cur_kf * it->second.p);
      const cv::Point2f expect(static_cast<float>(q.x), static_cast<float>(q.y));
      const cv::Point2f flow = expect - it->second.px, err = px[i] - expect;
      if (flow.dot(flow) < 1e-6) continue;
      figures.since_kf.add(err, flow);
      figures.surface[surfaceOf(T_w_kf_ * it->second.p)].add(err, flow);
    }
    std::vector<cv::Point2f> at_kf, now;
    for (const v::Track& tr : tracker_.tracks()) {
      const auto it = landmarks_.find(tr.id);
      const auto jt = pos.find(tr.id);
      if (it == landmarks_.end() || jt == pos.end()) continue;
      at_kf.push_back(it->second.px);
      now.push_back(jt->second);
    }
    return !selector_.decide(at_kf, now, keyframe_landmarks_, f.stamp - keyframe_t_).new_keyframe;
  }

  void makeKeyframe(const StereoFrame& f, const Pose3& T_w_c, std::unordered_map<std::int64_t, cv::Point2f>* pos) {
    const std::size_t before = tracker_.tracks().size();
    tracker_.detect(f.left);
    for (std::size_t i = before; i < tracker_.tracks().size(); ++i) {
      const v::Track& tr = tracker_.tracks()[i];
      double iz = 0.0;
      if (invDepthAt(f.left_depth, tr.pt.x, tr.pt.y, &iz)) birth_[tr.id] = T_w_c * K_.backProject(tr.pt.x, tr.pt.y, 1.0 / iz);
      (*pos)[tr.id] = tr.pt;
    }
    std::vector<std::int64_t> ids;
    std::vector<cv::Point2f> pts;
    std::vector<float> guess;
    for (const v::Track& tr : tracker_.tracks()) {
      const auto jt = pos->find(tr.id);
      if (jt == pos->end()) continue;
      ids.push_back(tr.id);
      pts.push_back(jt->second);
      float g = 0.f;
      const auto it = landmarks_.find(tr.id);
      if (it != landmarks_.end()) {
        const double z = (T_kf_prev_.inverse() * it->second.p).z();
        if (z > 1e-3) g = static_cast<float>(K_.fx * baseline_ / z);
      }
      guess.push_back(g);
    }
    const std::vector<v::DepthResult> d = matcher_.match(f.left, f.right, pts, K_, baseline_, guess);
    landmarks_.clear();
    kf_truth_.clear();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      double iz = 0.0;
      const bool truth = invDepthAt(f.left_depth, pts[i].x, pts[i].y, &iz);
      if (truth) kf_truth_[ids[i]] = {K_.backProject(pts[i].x, pts[i].y, 1.0 / iz), pts[i], Mat3::Zero()};
      if (!d[i].ok || (exact_depth_ && !truth)) continue;
      if (crease_margin_m_ > 0.0 && truth && onCrease(T_w_c * kf_truth_[ids[i]].p, crease_margin_m_)) continue;
      Landmark lm{exact_depth_ ? kf_truth_[ids[i]].p : d[i].point, pts[i], d[i].covariance};
      if (edge_weights_) {
        const Vec3 v_cur = T_kf_prev_.linear().transpose() * T_kf_prev_.translation();
        const Eigen::Vector2d hint = v::epipolarDirection(pts[i], v_cur, K_, edge_options_.min_motion_m);
        lm.weak = v::straightEdgeDirection(f.left, pts[i], hint, edge_options_);
        if (edge_truth_) lm.weak = truth && onCrease(T_w_c * kf_truth_[ids[i]].p, 0.04) ? hint : Eigen::Vector2d::Zero();
        if (truth) {
          const bool crease = onCrease(T_w_c * kf_truth_[ids[i]].p, 0.02);
          const bool flagged = lm.weak.squaredNorm() > 0.0;
          ++figures.edge_table[crease][flagged];
        }
      }
      landmarks_[ids[i]] = lm;
    }
    keyframe_landmarks_ = static_cast<int>(landmarks_.size());
    has_keyframe_ = keyframe_landmarks_ >= v::VisualOdometryOptions().min_keyframe_landmarks;
    keyframe_t_ = f.stamp;
    T_kf_prev_ = Pose3::Identity();
    T_w_kf_ = T_w_c;
    steps_since_keyframe_ = 0;
    ++figures.keyframes;
  }

  const Simulator& sim_;
  bool exact_tracks_, exact_depth_;
  double crease_margin_m_ = 0.0;
  bool edge_weights_ = false, edge_truth_ = false;
  v::StraightEdgeOptions edge_options_;
  v::PinholeIntrinsics K_;
  double baseline_;
  v::FeatureTracker tracker_;
  v::StereoMatcher matcher_;
  v::MotionEstimator estimator_;
  v::KeyframeSelector selector_;
  std::unordered_map<std::int64_t, Vec3> birth_;  ///< world point at the birth pixel
  std::unordered_map<std::int64_t, Landmark> landmarks_, kf_truth_;
  bool has_keyframe_ = false;
  int keyframe_landmarks_ = 0, steps_since_keyframe_ = 0;
  double keyframe_t_ = 0.0, last_t_ = 0.0;
  Pose3 T_kf_prev_ = Pose3::Identity(), T_w_kf_ = Pose3::Identity();
  cv::Mat prev_depth_;
};

class StageSink : public SimSink {
 public:
  explicit StageSink(const Simulator& sim) {
    for (int k = 0; k < 4; ++k) stages.push_back(std::make_unique<Stage>(sim, k >= 2, k % 2 == 1));
    stages.push_back(std::make_unique<Stage>(sim, false, false));
    stages.back()->dropCreaseLandmarks(0.06);
    stages.push_back(std::make_unique<Stage>(sim, false, false));
    stages.back()->useEdgeWeights();
    stages.push_back(std::make_unique<Stage>(sim, false, false));
    stages.back()->useEdgeWeights(true);
  }
  void onStereo(const StereoFrame& f) override {
    for (auto& s : stages) s->frame(f);
  }
  /// real/real, real/exact depth, exact/real, exact/exact, real/real without crease landmarks
  std::vector<std::unique_ptr<Stage>> stages;
};

// One frame from fresh FAST features into the rendered next image and into the previous image
// warped exactly into the next view, by surface (floor split by stereo depth at detection).
class PairSink : public SimSink {
 public:
  explicit PairSink(const Simulator& sim) : sim_(sim), K_(pinholeOf(sim.rig().camera)) {}
  void onStereo(const StereoFrame& f) override {
    if (!prev_.left.empty() && frame_ % 3 == 0) pair(prev_, f);
    prev_.stamp = f.stamp;
    prev_.left = f.left.clone();
    prev_.right = f.right.clone();
    prev_.left_depth = f.left_depth.clone();
    ++frame_;
  }
  enum Group { kFloorStereo = 0, kFloorNoStereo, kCeilingGroup, kWallGroup, kGroups };
  FlowScale rendered[kGroups], warped[kGroups], rendered_all, warped_all;

 private:
  Pose3 cameraPose(double t) const { return sim_.trajectory().pose(t) * sim_.rig().T_base_camera; }
  void pair(const StereoFrame& a, const StereoFrame& b) {
    const Pose3 T_w_a = cameraPose(a.stamp);
    const Pose3 T_b_a = cameraPose(b.stamp).inverse() * T_w_a, T_a_b = T_b_a.inverse();
    cv::Mat mapx(b.left.size(), CV_32FC1, cv::Scalar(-1)), mapy(b.left.size(), CV_32FC1, cv::Scalar(-1));
    for (int y = 0; y < b.left.rows; ++y)
      for (int x = 0; x < b.left.cols; ++x) {
        const float z = b.left_depth.at<float>(y, x);
        if (!std::isfinite(z) || z <= 0.f) continue;
        const Vec3 pa = T_a_b * K_.backProject(x, y, z);
        if (pa.z() < 0.05) continue;
        const cv::Point2d q = K_.project(pa);
        mapx.at<float>(y, x) = static_cast<float>(q.x);
        mapy.at<float>(y, x) = static_cast<float>(q.y);
      }
    cv::Mat synth;
    cv::remap(a.left, synth, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    for (int k = 0; k < 2; ++k) {
      v::FeatureTracker tr;
      const v::FeatureTrackerOptions& o = tr.options();
      tr.track(v::buildPyramid(a.left, o.klt_window, o.klt_levels));
      tr.detect(a.left);
      const std::vector<cv::Point2f> pts = tr.points();
      const std::vector<v::DepthResult> d = v::StereoMatcher().match(a.left, a.right, pts, K_, sim_.rig().camera.baseline);
      std::unordered_map<std::int64_t, std::pair<cv::Point2f, bool>> at_a;
      for (std::size_t i = 0; i < pts.size(); ++i) at_a[tr.tracks()[i].id] = {pts[i], d[i].ok};
      tr.track(v::buildPyramid(k == 0 ? b.left : synth, o.klt_window, o.klt_levels));
      for (const v::Track& t : tr.tracks()) {
        const cv::Point2f p0 = at_a[t.id].first;
        double iz = 0.0;
        if (!invDepthAt(a.left_depth, p0.x, p0.y, &iz)) continue;
        const Vec3 pa = K_.backProject(p0.x, p0.y, 1.0 / iz);
        const cv::Point2d q = K_.project(T_b_a * pa);
        const cv::Point2f expect(static_cast<float>(q.x), static_cast<float>(q.y));
        const cv::Point2f flow = expect - p0, err = t.pt - expect;
        if (flow.dot(flow) < 1e-6 || err.dot(err) > 1.0) continue;
        const Surface s = surfaceOf(T_w_a * pa);
        if (s == kCrease || s == kOther) continue;
        const Group g = s == kFloor ? (at_a[t.id].second ? kFloorStereo : kFloorNoStereo)
                                    : (s == kCeiling ? kCeilingGroup : kWallGroup);
        (k == 0 ? rendered : warped)[g].add(err, flow);
        (k == 0 ? rendered_all : warped_all).add(err, flow);
      }
    }
  }

  const Simulator& sim_;
  v::PinholeIntrinsics K_;
  StereoFrame prev_;
  int frame_ = 0;
};

void printFlow(const char* name, const FlowScale& f) { std::printf("  %s n %d %+.3f %%", name, f.n, f.percent()); }

/// Measurement runs: DFS_STAGE_SCENARIO / DFS_STAGE_SEED / DFS_STAGE_SECONDS override the
/// scenario, seed and duration (the assertions hold for the defaults only).
std::string envOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

TEST(VisualStageBias, CorridorCreaseTracksMakeTheScaleBias) {
  const std::string scenario = envOr("DFS_STAGE_SCENARIO", "corridor");
  ScenarioOptions so = dynamic_fusion_slam::test::stereoOnlyScenario(scenario, std::stod(envOr("DFS_STAGE_SECONDS", "15")));
  so.seed = std::stoi(envOr("DFS_STAGE_SEED", "101"));
  Simulator sim(so);
  StageSink sink(sim);
  sim.run(sink);
  std::printf("%s seed %d, %.0f s:\n", scenario.c_str(), static_cast<int>(so.seed), std::stod(envOr("DFS_STAGE_SECONDS", "15")));
  for (const auto& s : sink.stages) {
    const StageFigures& f = s->figures;
    std::printf("%-26s steps %d keyframes %d: forward scale %+.3f %%, pitch %+.4f deg/step (se %.4f)\n",
                s->name().c_str(), f.steps, f.keyframes, f.scalePercent(), f.pitchDeg(), f.pitchSeDeg());
    if (f.landmark_steps.n == 0) continue;
    std::printf("   since the keyframe (inliers):");
    printFlow("all", f.since_kf);
    for (int k = 0; k < kSurfaces; ++k) printFlow(kSurfaceName[k], f.surface[k]);
    if (f.edge_table[0][0] + f.edge_table[0][1] + f.edge_table[1][0] + f.edge_table[1][1] > 0)
      std::printf("   straight edge: crease landmarks %d of %d, others %d of %d\n", f.edge_table[1][1],
                  f.edge_table[1][0] + f.edge_table[1][1], f.edge_table[0][1], f.edge_table[0][0] + f.edge_table[0][1]);
    std::printf("\n   frame to frame:");
    printFlow("landmarks", f.landmark_steps);
    printFlow("first step after a keyframe", f.first_step_landmarks);
    printFlow("tracks without depth", f.other_steps);
    std::printf("\n");
  }
  const StageFigures& exact = sink.stages[3]->figures;
  const StageFigures& exact_tracks = sink.stages[2]->figures;
  ASSERT_GT(exact.steps, 250);
  ASSERT_GT(exact_tracks.steps, 250);
  // With exact tracks and depth the loop (PnP, refinement, keyframes) is unbiased ...
  EXPECT_LT(std::abs(exact.scalePercent()), 0.1);
  EXPECT_LT(std::abs(exact.pitchDeg()), 0.0003);
  // ... and with exact tracks the stereo depth leaves little of the bias.
  EXPECT_LT(std::abs(exact_tracks.scalePercent()), 0.7);
  EXPECT_LT(std::abs(exact_tracks.pitchDeg()), 0.002);
  // The landmarks on the creases make most of the real tracks' bias.
  const StageFigures& real = sink.stages[0]->figures;
  const StageFigures& no_crease = sink.stages[4]->figures;
  ASSERT_GT(no_crease.steps, 250);
  EXPECT_GT(real.scalePercent(), 1.0);
  EXPECT_LT(std::abs(no_crease.scalePercent()), 0.5 * real.scalePercent());
}

TEST(VisualStageBias, CorridorOneFrameTrackingRenderedAndWarped) {
  ScenarioOptions so = dynamic_fusion_slam::test::stereoOnlyScenario("corridor", 10.0);
  so.seed = 101;
  Simulator sim(so);
  PairSink sink(sim);
  sim.run(sink);
  const char* names[PairSink::kGroups] = {"floor with stereo depth", "floor without", "ceiling", "walls"};
  for (int k = 0; k < 2; ++k) {
    std::printf("%s:", k == 0 ? "into the rendered image" : "into the warped image  ");
    printFlow("all", k == 0 ? sink.rendered_all : sink.warped_all);
    for (int g = 0; g < PairSink::kGroups; ++g) printFlow(names[g], (k == 0 ? sink.rendered : sink.warped)[g]);
    std::printf("\n");
  }
  ASSERT_GT(sink.warped_all.n, 5000);
  // On average over its features the tracker is unbiased over one frame.
  EXPECT_LT(std::abs(sink.warped_all.percent()), 0.1);
  EXPECT_LT(std::abs(sink.rendered_all.percent()), 0.3);
}

}  // namespace
