// Grid-bucketed detection and KLT tracking with the forward-backward check.
#include "dynamic_fusion_slam/core/visual/feature_tracker.h"
#include "dynamic_fusion_slam/core/visual/image_quality.h"

#include "test_visual_synthetic.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <set>

namespace v = dynamic_fusion_slam::core::visual;
namespace vs = dfs_test::visual_synth;

namespace {
cv::Mat testImage() {
  return vs::render(vs::Room(), vs::testIntrinsics(), vs::poseYaw(0.0, {0, 0, 0}));
}
}  // namespace

TEST(VisualFeatureTracker, DetectionIsSpreadCappedAndAwayFromBorders) {
  v::FeatureTrackerOptions o;
  ASSERT_TRUE(o.validate().empty());
  v::FeatureTracker tr(o);
  const cv::Mat img = testImage();
  tr.track(v::buildPyramid(img, o.klt_window, o.klt_levels));
  const int n = tr.detect(img);
  EXPECT_GT(n, 150);
  EXPECT_LE(n, o.grid_rows * o.grid_cols * o.max_per_cell);
  std::vector<int> per_cell(o.grid_rows * o.grid_cols, 0);
  std::set<std::int64_t> ids;
  for (const v::Track& t : tr.tracks()) {
    EXPECT_GE(t.pt.x, o.border_px);
    EXPECT_GE(t.pt.y, o.border_px);
    EXPECT_LT(t.pt.x, img.cols - o.border_px);
    EXPECT_LT(t.pt.y, img.rows - o.border_px);
    EXPECT_EQ(t.age, 0);
    ids.insert(t.id);
    const int c = static_cast<int>(t.pt.x * o.grid_cols / img.cols);
    const int r = static_cast<int>(t.pt.y * o.grid_rows / img.rows);
    ++per_cell[r * o.grid_cols + c];
  }
  EXPECT_EQ(ids.size(), tr.tracks().size());
  for (int c : per_cell) EXPECT_LE(c, o.max_per_cell);
  EXPECT_GT(v::featureCoverage(tr.points(), img.size(), o.grid_rows, o.grid_cols), 0.8);
  // Minimum distance between features.
  const auto& t = tr.tracks();
  for (std::size_t i = 0; i < t.size(); ++i)
    for (std::size_t j = i + 1; j < t.size(); ++j)
      EXPECT_GE(cv::norm(t[i].pt - t[j].pt), o.min_distance_px - 1e-3);
  // A second detection adds nothing where the cells are full.
  EXPECT_EQ(tr.detect(img), 0);
}

TEST(VisualFeatureTracker, TracksAKnownShiftAndRejectsUnrelatedImages) {
  v::FeatureTrackerOptions o;
  v::FeatureTracker tr(o);
  const cv::Mat img = testImage();
  tr.track(v::buildPyramid(img, o.klt_window, o.klt_levels));
  tr.detect(img);
  const std::vector<v::Track> before = tr.tracks();
  const cv::Point2f shift(3.5f, -2.25f);
  cv::Mat moved;
  const cv::Mat A = (cv::Mat_<double>(2, 3) << 1, 0, shift.x, 0, 1, shift.y);
  cv::warpAffine(img, moved, A, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const int kept = tr.track(v::buildPyramid(moved, o.klt_window, o.klt_levels));
  EXPECT_GT(kept, static_cast<int>(0.9 * before.size()));
  EXPECT_EQ(tr.trackedCount(), kept);
  int checked = 0, precise = 0;
  for (const v::Track& t : tr.tracks()) {
    for (const v::Track& b : before)
      if (b.id == t.id) {
        const double e = cv::norm(t.pt - b.pt - shift);
        EXPECT_LT(e, 0.5);
        precise += e < 0.1 ? 1 : 0;
        EXPECT_EQ(t.prev_pt, b.pt);
        EXPECT_EQ(t.age, 1);
        ++checked;
      }
  }
  EXPECT_EQ(checked, kept);
  EXPECT_GT(precise, static_cast<int>(0.85 * kept));  // sub-pixel on most features
  // Remove by id.
  const std::int64_t id0 = tr.tracks().front().id;
  tr.remove({id0});
  for (const v::Track& t : tr.tracks()) EXPECT_NE(t.id, id0);
  // An unrelated image: the forward-backward check drops most tracks.
  const cv::Mat other = vs::makeTexture(640, 480, 99);
  const int survived = tr.track(v::buildPyramid(other, o.klt_window, o.klt_levels));
  EXPECT_LT(survived, static_cast<int>(0.2 * before.size()));
  // Image size change: tracks are dropped, no crash.
  tr.detect(other);
  cv::Mat small;
  cv::resize(other, small, cv::Size(320, 240));
  EXPECT_EQ(tr.track(v::buildPyramid(small, o.klt_window, o.klt_levels)), 0);
  EXPECT_TRUE(tr.tracks().empty());
  EXPECT_EQ(tr.detect(cv::Mat()), 0);
  v::FeatureTrackerOptions bad;
  bad.klt_window = 8;
  bad.fb_threshold_px = 0.0;
  EXPECT_NE(bad.validate().find("klt_window"), std::string::npos);
  EXPECT_NE(bad.validate().find("fb_threshold_px"), std::string::npos);
}
