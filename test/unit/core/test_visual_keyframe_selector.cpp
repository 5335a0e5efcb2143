// Keyframe decisions by parallax, tracked share, landmark count and interval.
#include "dynamic_fusion_slam/core/visual/keyframe_selector.h"

#include <gtest/gtest.h>

namespace v = dynamic_fusion_slam::core::visual;

TEST(VisualKeyframeSelector, EachCriterionFires) {
  v::KeyframeSelectorOptions o;
  o.min_parallax_px = 10.0;
  o.min_tracked_share = 0.5;
  o.min_landmarks = 10;
  o.max_interval_s = 1.0;
  ASSERT_TRUE(o.validate().empty());
  const v::KeyframeSelector s(o);
  std::vector<cv::Point2f> kf, now;
  for (int i = 0; i < 50; ++i) {
    kf.emplace_back(10.f * i, 5.f);
    now.emplace_back(10.f * i + 3.f, 9.f);  // moved by 5 px
  }
  v::KeyframeDecision d = s.decide(kf, now, 60, 0.1);
  EXPECT_FALSE(d.new_keyframe) << d.reason;
  EXPECT_NEAR(d.median_parallax_px, 5.0, 1e-6);
  EXPECT_NEAR(d.tracked_share, 50.0 / 60.0, 1e-12);
  for (auto& p : now) p.x += 12.f;
  EXPECT_NE(s.decide(kf, now, 60, 0.1).reason.find("parallax"), std::string::npos);
  for (auto& p : now) p.x -= 12.f;
  EXPECT_NE(s.decide(kf, now, 120, 0.1).reason.find("tracked share"), std::string::npos);
  EXPECT_NE(s.decide(std::vector<cv::Point2f>(kf.begin(), kf.begin() + 5),
                     std::vector<cv::Point2f>(now.begin(), now.begin() + 5), 6, 0.1)
                .reason.find("few landmarks"),
            std::string::npos);
  EXPECT_NE(s.decide(kf, now, 60, 1.5).reason.find("interval"), std::string::npos);
  EXPECT_TRUE(s.decide({}, {}, 0, 0.0).new_keyframe);
  v::KeyframeSelectorOptions bad;
  bad.min_tracked_share = 1.5;
  EXPECT_FALSE(bad.validate().empty());
}
