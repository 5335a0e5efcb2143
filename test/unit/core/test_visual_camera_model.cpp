// Camera calibration checks, undistortion/rectification maps and the stereo rig.
#include "dynamic_fusion_slam/core/visual/camera_model.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace v = dynamic_fusion_slam::core::visual;
using dynamic_fusion_slam::core::Pose3;
using dynamic_fusion_slam::core::Vec3;

namespace {
// EuRoC cam0-like raw calibration (752x480, strong barrel distortion).
v::CameraCalibration raw0() {
  return v::makeCalibration(752, 480, 458.654, 457.296, 367.215, 248.375,
                            {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}
}  // namespace

TEST(VisualCameraModel, ValidateRejectsBrokenCalibrations) {
  EXPECT_TRUE(raw0().validate().empty());
  v::CameraCalibration c = raw0();
  c.K[0] = 0.0;
  EXPECT_NE(c.validate().find("zero or missing intrinsics"), std::string::npos);
  c = v::CameraCalibration();  // all-zero K as in an unset camera_info
  EXPECT_NE(c.validate().find("zero or missing intrinsics"), std::string::npos);
  EXPECT_NE(c.validate().find("image size"), std::string::npos);
  c = raw0();
  c.D = {0.1, 0.2, 0.3};
  EXPECT_NE(c.validate().find("coefficients"), std::string::npos);
  c = raw0();
  c.distortion_model = "equidistant";
  EXPECT_NE(c.validate().find("unsupported distortion model"), std::string::npos);
  c = raw0();
  c.K[2] = std::nan("");
  EXPECT_NE(c.validate().find("non-finite"), std::string::npos);
  c = raw0();
  c.R = {{2, 0, 0, 0, 1, 0, 0, 0, 1}};
  EXPECT_NE(c.validate().find("R is not a rotation"), std::string::npos);
  v::RectifyingCamera cam;
  std::string why;
  EXPECT_FALSE(cam.configure(v::CameraCalibration(), &why));
  EXPECT_FALSE(why.empty());
  EXPECT_FALSE(cam.configured());
}

TEST(VisualCameraModel, RectifiedCalibrationPassesImagesThrough) {
  v::CameraCalibration c = v::makeCalibration(640, 480, 400, 400, 319.5, 239.5);
  EXPECT_TRUE(c.isRectified());
  v::RectifyingCamera cam;
  ASSERT_TRUE(cam.configure(c, nullptr));
  EXPECT_FALSE(cam.needsRemap());
  const cv::Mat img(480, 640, CV_8UC1, cv::Scalar(7));
  EXPECT_EQ(cam.rectify(img).data, img.data);  // no copy
  EXPECT_DOUBLE_EQ(cam.intrinsics().fx, 400.0);
}

TEST(VisualCameraModel, UndistortionPutsAPointAtItsPinholeProjection) {
  const v::CameraCalibration c = raw0();
  v::RectifyingCamera cam;
  ASSERT_TRUE(cam.configure(c, nullptr));
  ASSERT_TRUE(cam.needsRemap());
  // A 3D point projected with the distortion model into the raw image (a bright blob there)
  // must appear at the ideal pinhole pixel after rectification.
  const cv::Mat K = (cv::Mat_<double>(3, 3) << c.K[0], 0, c.K[2], 0, c.K[4], c.K[5], 0, 0, 1);
  const std::vector<cv::Point3d> P{{-1.2, -0.7, 2.0}};
  std::vector<cv::Point2d> raw_px;
  cv::projectPoints(P, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, cv::Mat(c.D), raw_px);
  cv::Mat raw(480, 752, CV_8UC1, cv::Scalar(0));
  cv::circle(raw, cv::Point(static_cast<int>(std::lround(raw_px[0].x * 16)),
                            static_cast<int>(std::lround(raw_px[0].y * 16))),
             3 * 16, cv::Scalar(255), cv::FILLED, cv::LINE_AA, 4);
  const cv::Mat rect = cam.rectify(raw);
  const cv::Moments m = cv::moments(rect);
  const double u = m.m10 / m.m00, vv = m.m01 / m.m00;
  const cv::Point2d ideal = cam.intrinsics().project(Vec3(P[0].x, P[0].y, P[0].z));
  EXPECT_NEAR(u, ideal.x, 0.6);
  EXPECT_NEAR(vv, ideal.y, 0.6);
  // The distortion moved it by many pixels, so the test is not vacuous.
  EXPECT_GT(std::hypot(raw_px[0].x - ideal.x, raw_px[0].y - ideal.y), 10.0);
}

TEST(VisualCameraModel, StereoRigFromRawAndFromCameraInfo) {
  v::CameraCalibration l = raw0();
  v::CameraCalibration r = v::makeCalibration(752, 480, 457.587, 456.134, 379.999, 255.238,
                                              {-0.28368365, 0.07451284, -0.00010473, -3.5559e-05});
  Pose3 T_r_l = Pose3::Identity();
  T_r_l.linear() = Eigen::AngleAxisd(0.01, Vec3::UnitY()).toRotationMatrix();
  T_r_l.translation() = Vec3(-0.11, 0.001, 0.0005);
  v::StereoRig rig;
  std::string why;
  ASSERT_TRUE(rig.configureFromRaw(l, r, T_r_l, &why)) << why;
  EXPECT_NEAR(rig.baseline(), T_r_l.translation().norm(), 1e-6);
  EXPECT_TRUE(rig.left().needsRemap());
  const Eigen::Matrix3d R = rig.rawFromRectified().linear();
  EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-9);

  // Errors: zero baseline, size mismatch.
  EXPECT_FALSE(rig.configureFromRaw(l, r, Pose3::Identity(), &why));
  EXPECT_FALSE(rig.configured());
  v::CameraCalibration small = r;
  small.width = 640;
  EXPECT_FALSE(rig.configureFromRaw(l, small, T_r_l, &why));
  EXPECT_NE(why.find("sizes differ"), std::string::npos);

  // CameraInfo-style rectified pair: baseline from P(0,3) = -fx * B.
  v::CameraCalibration a = v::makeCalibration(640, 480, 400, 400, 320, 240);
  v::CameraCalibration b = a;
  a.P = {{400, 0, 320, 0, 0, 400, 240, 0, 0, 0, 1, 0}};
  b.P = {{400, 0, 320, -400 * 0.12, 0, 400, 240, 0, 0, 0, 1, 0}};
  ASSERT_TRUE(rig.configure(a, b, &why)) << why;
  EXPECT_NEAR(rig.baseline(), 0.12, 1e-12);
  EXPECT_FALSE(rig.left().needsRemap());
  b.P[3] = 0.0;
  EXPECT_FALSE(rig.configure(a, b, &why));
  EXPECT_NE(why.find("baseline"), std::string::npos);
  b.P = {{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}};
  EXPECT_FALSE(rig.configure(a, b, &why));
}

TEST(VisualCameraModel, RgbdCameraChecksDepthRange) {
  v::RgbdCamera cam;
  std::string why;
  const v::CameraCalibration c = v::makeCalibration(640, 480, 525, 525, 319.5, 239.5);
  EXPECT_FALSE(cam.configure(c, 0.0, 5.0, &why));
  EXPECT_FALSE(cam.configure(c, 3.0, 1.0, &why));
  EXPECT_FALSE(cam.configure(v::CameraCalibration(), 0.3, 5.0, &why));
  EXPECT_TRUE(cam.configure(c, 0.3, 5.0, &why)) << why;
  EXPECT_TRUE(cam.configured());
}
