// VisualOdometry on rendered stereo / RGB-D sequences with known motion: motion recovery,
// body-frame conversion, image faults (darkness, glare, blur, frozen) and every bad input.
#include "dynamic_fusion_slam/core/visual/visual_odometry.h"

#include "test_visual_synthetic.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

namespace v = dynamic_fusion_slam::core::visual;
namespace vs = dfs_test::visual_synth;
using dynamic_fusion_slam::core::Pose3;
using dynamic_fusion_slam::core::SensorKind;
using dynamic_fusion_slam::core::Vec3;

namespace {

constexpr double kBaseline = 0.12;
constexpr double kDt = 0.05;

/// Camera pose (world = first camera) of frame i: forward/sideways drift and a slow yaw.
Pose3 truePose(int i) {
  return vs::poseYaw(0.004 * i, Vec3(0.015 * i, 0.002 * i, 0.02 * i));
}

struct StereoFrame {
  cv::Mat left, right, depth;
};

StereoFrame renderFrame(const vs::Room& room, const Pose3& T_w_c) {
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  StereoFrame f;
  Pose3 T_c_r = Pose3::Identity();
  T_c_r.translation() = Vec3(kBaseline, 0, 0);
  f.left = vs::render(room, K, T_w_c, &f.depth);
  f.right = vs::render(room, K, T_w_c * T_c_r);
  return f;
}

class VisualOdometryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int i = 0; i < 12; ++i) frames_.push_back(renderFrame(room_, truePose(i)));
  }
  v::VisualOdometry makeVo(const v::VisualOdometryOptions& opt = v::VisualOdometryOptions()) {
    v::VisualOdometry vo(opt);
    EXPECT_TRUE(vo.setStereoRig(vs::testRig(kBaseline)));
    return vo;
  }
  void expectMotion(const v::VisualOdometryResult& r, int from, int to, double tol_m = 0.003,
                    double tol_rad = 0.002) {
    ASSERT_TRUE(r.measurement.valid) << r.reason;
    const Pose3 truth = truePose(from).inverse() * truePose(to);
    const Pose3 err = truth.inverse() * r.measurement.pose;
    EXPECT_LT(err.translation().norm(), tol_m) << "frames " << from << "->" << to;
    EXPECT_LT(vs::angleOf(err), tol_rad) << "frames " << from << "->" << to;
  }
  vs::Room room_;
  std::vector<StereoFrame> frames_;
};

}  // namespace

TEST_F(VisualOdometryTest, RecoversStereoMotionWithCovariance) {
  v::VisualOdometry vo = makeVo();
  ASSERT_TRUE(vo.optionsError().empty()) << vo.optionsError();
  v::VisualOdometryResult r0 = vo.processStereo(0.0, frames_[0].left, frames_[0].right);
  EXPECT_FALSE(r0.measurement.valid);
  EXPECT_TRUE(r0.accepted);
  EXPECT_TRUE(r0.keyframe);
  EXPECT_GT(r0.landmark_count, 100);
  Pose3 acc = Pose3::Identity();
  for (int i = 1; i < 12; ++i) {
    const v::VisualOdometryResult r = vo.processStereo(i * kDt, frames_[i].left, frames_[i].right);
    EXPECT_EQ(r.measurement.kind, SensorKind::Stereo);
    EXPECT_DOUBLE_EQ(r.measurement.t_start, (i - 1) * kDt);
    EXPECT_DOUBLE_EQ(r.measurement.t_end, i * kDt);
    expectMotion(r, i - 1, i);
    const auto& q = r.measurement.quality;
    EXPECT_GT(q.tracked_count, 100);
    EXPECT_GT(q.inlier_ratio, 0.9);
    EXPECT_LT(q.residual_rms, 0.5);
    EXPECT_GT(q.coverage, v::kMinFeatureCoverage);
    EXPECT_EQ(q.dropout_count, 0);
    // Covariance: symmetric positive definite, small (sub-centimetre, sub-degree sigmas).
    const auto& C = r.measurement.covariance;
    EXPECT_LT((C - C.transpose()).norm(), 1e-12);
    Eigen::SelfAdjointEigenSolver<dynamic_fusion_slam::core::Mat6> es(C);
    EXPECT_GT(es.eigenvalues()(0), 0.0);
    EXPECT_LT(std::sqrt(C(0, 0)), 0.01);
    EXPECT_LT(std::sqrt(C(5, 5)), 0.01);
    EXPECT_GT(q.hessian_eigenvalues[0], 0.0);
    acc = acc * r.measurement.pose;
  }
  const Pose3 err = truePose(11).inverse() * acc;
  EXPECT_LT(err.translation().norm(), 0.01);
  EXPECT_LT(vs::angleOf(err), 0.005);
  const cv::Mat dbg = vo.drawTracks();
  EXPECT_EQ(dbg.type(), CV_8UC3);
  EXPECT_EQ(dbg.size(), frames_[0].left.size());
}

TEST_F(VisualOdometryTest, FrameToFrameModeAndBodyFrameExtrinsic) {
  // Camera looking forward on a body with x forward, z up (REP-103): T_body_camera rotates
  // optical (z fwd, x right, y down) into the body frame, mounted 0.1 m ahead, 0.2 m up.
  v::VisualOdometryOptions opt;
  opt.frame_to_frame = true;
  Pose3 T_bc = Pose3::Identity();
  T_bc.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T_bc.translation() = Vec3(0.1, 0.0, 0.2);
  opt.T_body_camera = T_bc;
  v::VisualOdometry vo = makeVo(opt);
  vo.processStereo(0.0, frames_[0].left, frames_[0].right);
  for (int i = 1; i < 6; ++i) {
    const v::VisualOdometryResult r = vo.processStereo(i * kDt, frames_[i].left, frames_[i].right);
    ASSERT_TRUE(r.measurement.valid) << r.reason;
    EXPECT_TRUE(r.keyframe);
    const Pose3 truth_cam = truePose(i - 1).inverse() * truePose(i);
    const Pose3 truth_body = T_bc * truth_cam * T_bc.inverse();
    const Pose3 err = truth_body.inverse() * r.measurement.pose;
    EXPECT_LT(err.translation().norm(), 0.003);
    EXPECT_LT(vs::angleOf(err), 0.002);
    // Forward camera motion (optical z) is body x: the body x step dominates.
    EXPECT_NEAR(r.measurement.pose.translation().x(), truth_body.translation().x(), 0.003);
  }
}

TEST_F(VisualOdometryTest, ImageFaultsMoveTheirFiguresAndRecover) {
  v::VisualOdometry vo = makeVo();
  double t = 0.0;
  int i = 0;
  auto good = [&]() {
    const v::VisualOdometryResult r = vo.processStereo(t, frames_[i].left, frames_[i].right);
    t += kDt;
    ++i;
    return r;
  };
  good();
  v::VisualOdometryResult r = good();
  ASSERT_TRUE(r.measurement.valid) << r.reason;
  const auto base = r.measurement.quality;
  EXPECT_FALSE(base.frozen);
  EXPECT_GT(base.illumination_mean, v::kMinIlluminationMean);
  EXPECT_GT(base.entropy, v::kMinEntropyBits);
  EXPECT_GT(base.blur, v::kMinBlurVariance);

  // Darkness: x0.05.
  {
    cv::Mat l, rr;
    frames_[i].left.convertTo(l, -1, 0.05);
    frames_[i].right.convertTo(rr, -1, 0.05);
    const v::VisualOdometryResult d = vo.processStereo(t, l, rr);
    std::printf("darkness: valid %d mean %.1f entropy %.2f blur %.1f saturated %.2f frozen %d tracked %d (%s)\n", d.measurement.valid, d.measurement.quality.illumination_mean, d.measurement.quality.entropy, d.measurement.quality.blur, d.image_quality.saturated_share, d.measurement.quality.frozen, d.measurement.quality.tracked_count, d.reason.c_str());
    t += kDt;
    ++i;
    EXPECT_LT(d.measurement.quality.illumination_mean, v::kMinIlluminationMean);
    EXPECT_LT(d.measurement.quality.entropy, v::kMinEntropyBits);
    EXPECT_TRUE(d.image_quality.dark());
    EXPECT_LT(d.measurement.quality.illumination_change, -v::kMaxIlluminationChange);
  }
  r = good();  // recovers
  EXPECT_TRUE(r.measurement.valid) << r.reason;
  EXPECT_GT(r.measurement.quality.illumination_mean, v::kMinIlluminationMean);
  EXPECT_GT(r.measurement.quality.illumination_change, v::kMaxIlluminationChange);

  // Glare: 60% of the image saturated.
  {
    cv::Mat l = frames_[i].left.clone(), rr = frames_[i].right.clone();
    l(cv::Rect(0, 0, 384, 480)).setTo(255);
    rr(cv::Rect(0, 0, 384, 480)).setTo(255);
    const v::VisualOdometryResult g = vo.processStereo(t, l, rr);
    std::printf("glare: valid %d mean %.1f entropy %.2f blur %.1f saturated %.2f frozen %d tracked %d (%s)\n", g.measurement.valid, g.measurement.quality.illumination_mean, g.measurement.quality.entropy, g.measurement.quality.blur, g.image_quality.saturated_share, g.measurement.quality.frozen, g.measurement.quality.tracked_count, g.reason.c_str());
    t += kDt;
    ++i;
    EXPECT_TRUE(g.image_quality.glare());
    EXPECT_GT(g.image_quality.saturated_share, v::kMaxSaturatedShare);
    // The fusion sees the share in the measurement (the reliability weights' glare cue).
    EXPECT_DOUBLE_EQ(g.measurement.quality.saturated_share, g.image_quality.saturated_share);
    EXPECT_LT(g.measurement.quality.entropy, v::kMinEntropyBits);
  }
  r = good();
  EXPECT_TRUE(r.measurement.valid) << r.reason;
  EXPECT_GE(r.measurement.quality.saturated_share, 0.0);
  EXPECT_LT(r.measurement.quality.saturated_share, v::kMaxSaturatedShare);
  EXPECT_GT(r.measurement.quality.entropy, v::kMinEntropyBits);
  EXPECT_FALSE(r.image_quality.glare());

  // Blur: big Gaussian kernel.
  {
    cv::Mat l, rr;
    cv::GaussianBlur(frames_[i].left, l, cv::Size(31, 31), 8.0);
    cv::GaussianBlur(frames_[i].right, rr, cv::Size(31, 31), 8.0);
    const v::VisualOdometryResult b = vo.processStereo(t, l, rr);
    std::printf("blur: valid %d mean %.1f entropy %.2f blur %.1f saturated %.2f frozen %d tracked %d (%s)\n", b.measurement.valid, b.measurement.quality.illumination_mean, b.measurement.quality.entropy, b.measurement.quality.blur, b.image_quality.saturated_share, b.measurement.quality.frozen, b.measurement.quality.tracked_count, b.reason.c_str());
    t += kDt;
    ++i;
    EXPECT_LT(b.measurement.quality.blur, v::kMinBlurVariance);
    EXPECT_TRUE(b.image_quality.blurred());
  }
  r = good();
  EXPECT_TRUE(r.measurement.valid) << r.reason;
  EXPECT_GT(r.measurement.quality.blur, v::kMinBlurVariance);

  // Frozen: the same pair twice (new stamp).
  {
    const v::VisualOdometryResult f =
        vo.processStereo(t, frames_[i - 1].left, frames_[i - 1].right);
    std::printf("frozen: valid %d mean %.1f entropy %.2f blur %.1f saturated %.2f frozen %d tracked %d (%s)\n", f.measurement.valid, f.measurement.quality.illumination_mean, f.measurement.quality.entropy, f.measurement.quality.blur, f.image_quality.saturated_share, f.measurement.quality.frozen, f.measurement.quality.tracked_count, f.reason.c_str());
    t += kDt;
    EXPECT_TRUE(f.measurement.quality.frozen);
    EXPECT_FALSE(f.measurement.valid);
    EXPECT_FALSE(f.accepted);
  }
  r = good();
  EXPECT_TRUE(r.measurement.valid) << r.reason;
  EXPECT_FALSE(r.measurement.quality.frozen);
  EXPECT_EQ(r.measurement.quality.dropout_count, 1);  // the frozen frame
}

TEST_F(VisualOdometryTest, BadInputIsRejectedAndStateKept) {
  v::VisualOdometry vo = makeVo();
  ASSERT_TRUE(vo.processStereo(0.0, frames_[0].left, frames_[0].right).accepted);
  ASSERT_TRUE(vo.processStereo(kDt, frames_[1].left, frames_[1].right).measurement.valid);
  const cv::Mat& L = frames_[2].left;
  const cv::Mat& R = frames_[2].right;
  auto expectRejected = [&](const v::VisualOdometryResult& r, const std::string& word) {
    EXPECT_FALSE(r.measurement.valid);
    EXPECT_FALSE(r.accepted);
    EXPECT_NE(r.reason.find(word), std::string::npos) << "reason: " << r.reason;
  };
  cv::Mat l16;
  L.convertTo(l16, CV_16U, 256.0);
  expectRejected(vo.processStereo(0.11, l16, R), "unsupported image type");
  cv::Mat lf;
  L.convertTo(lf, CV_32F);
  expectRejected(vo.processStereo(0.11, lf, R), "unsupported image type");
  expectRejected(vo.processStereo(0.11, cv::Mat(), R), "empty");
  expectRejected(vo.processStereo(0.11, L(cv::Rect(0, 0, 320, 240)).clone(), R), "differ");
  cv::Mat small_l, small_r;
  cv::resize(L, small_l, cv::Size(320, 240));
  cv::resize(R, small_r, cv::Size(320, 240));
  expectRejected(vo.processStereo(0.11, small_l, small_r), "calibration");
  expectRejected(vo.processStereo(0.11, cv::Mat::zeros(480, 640, CV_8UC1),
                                  cv::Mat::zeros(480, 640, CV_8UC1)),
                 "black");
  expectRejected(vo.processStereo(0.11, cv::Mat(480, 640, CV_8UC1, cv::Scalar(255)),
                                  cv::Mat(480, 640, CV_8UC1, cv::Scalar(255))),
                 "saturated");
  expectRejected(vo.processStereo(kDt, L, R), "duplicate or out of order");
  expectRejected(vo.processStereo(0.01, L, R), "duplicate or out of order");
  expectRejected(vo.processStereo(std::nan(""), L, R), "not finite");
  expectRejected(vo.processStereo(0.11, 0.13, L, R), "unsynchronised");
  // Colour is converted (explicitly allowed by default): frame 2 as BGR is accepted.
  cv::Mat lc, rc;
  cv::cvtColor(L, lc, cv::COLOR_GRAY2BGR);
  cv::cvtColor(R, rc, cv::COLOR_GRAY2BGR);
  const v::VisualOdometryResult ok = vo.processStereo(0.11, 0.1105, lc, rc);
  ASSERT_TRUE(ok.measurement.valid) << ok.reason;
  // State kept: the motion is from frame 1 (the last accepted) to frame 2.
  EXPECT_DOUBLE_EQ(ok.measurement.t_start, kDt);
  const Pose3 truth = truePose(1).inverse() * truePose(2);
  EXPECT_LT((truth.inverse() * ok.measurement.pose).translation().norm(), 0.003);
  EXPECT_EQ(ok.measurement.quality.dropout_count, 11);

  // Colour rejected when conversion is disabled.
  v::VisualOdometryOptions strict;
  strict.convert_color = false;
  v::VisualOdometry vo2 = makeVo(strict);
  expectRejected(vo2.processStereo(0.0, lc, rc), "unsupported image type");
}

TEST(VisualOdometryConfig, NoCameraOrBadOptionsRejectEveryFrame) {
  const cv::Mat img(480, 640, CV_8UC1, cv::Scalar(100));
  v::VisualOdometry none;
  v::VisualOdometryResult r = none.processStereo(0.0, img, img);
  EXPECT_FALSE(r.measurement.valid);
  EXPECT_NE(r.reason.find("no stereo camera model"), std::string::npos);
  r = none.processRgbd(0.0, img, cv::Mat(480, 640, CV_32FC1, cv::Scalar(1.0f)));
  EXPECT_NE(r.reason.find("no RGB-D camera model"), std::string::npos);

  v::VisualOdometryOptions bad;
  bad.tracker.klt_window = 4;
  bad.motion.min_inliers = 2;
  bad.sensor_id.clear();
  EXPECT_NE(bad.validate().find("klt_window"), std::string::npos);
  EXPECT_NE(bad.validate().find("min_inliers"), std::string::npos);
  EXPECT_NE(bad.validate().find("sensor_id"), std::string::npos);
  v::VisualOdometry vo(bad);
  vo.setStereoRig(vs::testRig());
  r = vo.processStereo(0.0, img, img);
  EXPECT_NE(r.reason.find("invalid options"), std::string::npos);
  EXPECT_TRUE(v::VisualOdometryOptions().validate().empty());

  v::StereoRig unconfigured;
  EXPECT_FALSE(v::VisualOdometry().setStereoRig(unconfigured));
}

TEST(VisualOdometryRgbd, RecoversMotionFromDepthImages) {
  const vs::Room room;
  const v::PinholeIntrinsics K = vs::testIntrinsics();
  v::RgbdCamera cam;
  std::string why;
  ASSERT_TRUE(cam.configure(v::makeCalibration(K.width, K.height, K.fx, K.fy, K.cx, K.cy), 0.3,
                            10.0, &why))
      << why;
  v::VisualOdometryOptions opt;
  opt.sensor_id = "rgbd";
  v::VisualOdometry vo(opt);
  ASSERT_TRUE(vo.setRgbdCamera(cam));
  cv::Mat depth;
  cv::Mat img = vs::render(room, K, truePose(0), &depth);
  v::VisualOdometryResult r = vo.processRgbd(0.0, img, depth);
  EXPECT_TRUE(r.accepted);
  EXPECT_GT(r.landmark_count, 100);
  for (int i = 1; i < 5; ++i) {
    img = vs::render(room, K, truePose(i), &depth);
    cv::Mat in_depth = depth;
    if (i == 2) depth.convertTo(in_depth, CV_16U, 1000.0);  // millimetres accepted too
    r = vo.processRgbd(i * kDt, img, in_depth);
    ASSERT_TRUE(r.measurement.valid) << r.reason;
    EXPECT_EQ(r.measurement.kind, SensorKind::Rgbd);
    const Pose3 err = (truePose(i - 1).inverse() * truePose(i)).inverse() * r.measurement.pose;
    EXPECT_LT(err.translation().norm(), 0.003);
    EXPECT_LT(vs::angleOf(err), 0.002);
  }
  cv::Mat d8;
  depth.convertTo(d8, CV_8U);
  r = vo.processRgbd(1.0, img, d8);
  EXPECT_FALSE(r.measurement.valid);
  EXPECT_NE(r.reason.find("unsupported depth type"), std::string::npos);
  r = vo.processRgbd(1.0, img, depth(cv::Rect(0, 0, 100, 100)));
  EXPECT_NE(r.reason.find("sizes differ"), std::string::npos);
}
