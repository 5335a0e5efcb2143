// Eq. 2: composite score, smoothing with the temporal prior, softmax weights.
#include "dynamic_fusion_slam/core/fusion/reliability_weights.h"
#include "dynamic_fusion_slam/core/visual/image_quality.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace dynamic_fusion_slam::core;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();

ReliabilityInput innovation(double d2) {
  ReliabilityInput in;
  in.mahalanobis_sq = d2;
  in.dof = 6;
  return in;
}

/// Five steps of a camera with @p cam's figures beside a LiDAR with the same consistent
/// innovations; the camera's score parts after the last.
ScoreParts cameraBesideLidar(ReliabilityWeights* rw, const ReliabilityInput& cam) {
  const ReliabilityInput lidar = innovation(6.0);
  ScoreParts p;
  for (int k = 0; k < 5; ++k) {
    p = rw->update("cam", cam);
    rw->update("lidar", lidar);
  }
  return p;
}

/// A cue's threshold option @p field: at @p tolerant (valid) @p cam's figures no longer count;
/// 0 and NaN are refused.
void expectThresholdOption(double ReliabilityOptions::*field, double tolerant, const ReliabilityInput& cam) {
  ReliabilityOptions o;
  o.*field = tolerant;
  ReliabilityWeights rw(o);
  const ScoreParts p = rw.update("cam", cam);
  EXPECT_DOUBLE_EQ(p.quality, 0.0);
  EXPECT_DOUBLE_EQ(p.failure, 0.0);
  EXPECT_EQ(o.validate(), "");
  o.*field = 0.0;
  EXPECT_NE(o.validate(), "");
  o.*field = kNaN;
  EXPECT_NE(o.validate(), "");
}
}  // namespace

TEST(FusionReliabilityWeights, MahalanobisPartNormalisedByDof) {
  EXPECT_DOUBLE_EQ(mahalanobisPart(6.0, 6), 0.0);   // at the chi-square expectation
  EXPECT_DOUBLE_EQ(mahalanobisPart(3.0, 6), 0.0);   // below it: clamped at 0
  EXPECT_DOUBLE_EQ(mahalanobisPart(54.0, 6), 8.0);  // 3 sigma per component: 9 - 1
  EXPECT_DOUBLE_EQ(mahalanobisPart(12.0, 3), 3.0);
  EXPECT_DOUBLE_EQ(mahalanobisPart(1e9, 6), kMaxMahalanobisPart);
  EXPECT_DOUBLE_EQ(mahalanobisPart(kNaN, 6), 0.0);
  EXPECT_DOUBLE_EQ(mahalanobisPart(-1.0, 6), 0.0);
  EXPECT_DOUBLE_EQ(mahalanobisPart(10.0, 0), 0.0);
}

namespace {
FigureReference reference(double mean, double sd = 0.0) {
  FigureReference r;
  r.mean = mean;
  r.sd = sd;
  return r;
}
QualityReferences references(double entropy, double inlier, double degeneracy) {
  QualityReferences r;
  r.entropy = reference(entropy);
  r.inlier = reference(inlier);
  r.degeneracy = reference(degeneracy);
  return r;
}
}  // namespace

TEST(FusionReliabilityWeights, QualityChangePart) {
  const QualityReferences ref = references(7.0, 0.9, 0.1);
  const QualityReferences none;  // no references yet
  QualityFigures q;
  EXPECT_DOUBLE_EQ(qualityChangePart(q, ref, 0.0), 0.0);  // nothing available
  q.entropy = 3.5;       // half the reference: 0.5
  q.inlier_ratio = 0.6;  // 0.3 below the reference
  q.degeneracy = 0.3;    // 0.2 above the reference
  q.frozen = true;
  EXPECT_NEAR(qualityChangePart(q, ref, 0.0), 0.5 + 0.3 + 0.2 + 1.0, 1e-12);
  EXPECT_NEAR(qualityChangePart(q, none, 0.0), 1.0, 1e-12);  // only the frozen flag
  q.frozen = false;
  q.degeneracy = 0.05;  // below the reference: no cue
  q.entropy = 8.0;      // increases are not penalised
  q.inlier_ratio = 0.95;
  EXPECT_DOUBLE_EQ(qualityChangePart(q, ref, 0.0), 0.0);
  q.entropy = kNaN;
  q.degeneracy = kNaN;
  EXPECT_DOUBLE_EQ(qualityChangePart(q, ref, 0.0), 0.0);
  // A degenerate place is not a change: a LiDAR in a corridor (degeneracy 0.9 against its
  // reference 0.9) scores nothing; the front-end already widened that direction.
  q.degeneracy = 0.9;
  EXPECT_DOUBLE_EQ(qualityChangePart(q, references(7.0, 0.9, 0.9), 0.0), 0.0);
  q.degeneracy = 1.7;  // clamped to 1
  EXPECT_NEAR(qualityChangePart(q, references(7.0, 0.9, 0.4), 0.0), 0.6, 1e-12);
}

TEST(FusionReliabilityWeights, ChangesWithinTheFiguresOwnNoiseDoNotCount) {
  // dropBeyondNoise: max(0, mean - value - z sd).
  EXPECT_NEAR(dropBeyondNoise(0.8, reference(0.9, 0.02), 2.0), 0.06, 1e-12);
  EXPECT_DOUBLE_EQ(dropBeyondNoise(0.88, reference(0.9, 0.02), 2.0), 0.0);  // 1 sd
  EXPECT_NEAR(dropBeyondNoise(0.88, reference(0.9, 0.02), 0.0), 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(dropBeyondNoise(0.88, reference(-1.0), 0.0), 0.0);  // no reference
  EXPECT_DOUBLE_EQ(dropBeyondNoise(kNaN, reference(0.9), 0.0), 0.0);
  // Entropy 6.11 against 6.2 +- 0.06 (a healthy camera's own spread): a drop of 1.5 sd,
  // nothing at z = 2; 5.0 is a change of 1.08 beyond the noise, 1.08 / 6.2 of the reference.
  QualityReferences ref;
  ref.entropy = reference(6.2, 0.06);
  ref.degeneracy = reference(0.44, 0.08);  // a stereo camera in the corridor
  QualityFigures q;
  q.entropy = 6.11;
  q.degeneracy = 0.56;  // 1.5 sd up
  EXPECT_DOUBLE_EQ(qualityChangePart(q, ref, 2.0), 0.0);
  EXPECT_GT(qualityChangePart(q, ref, 0.0), 0.1);
  q.entropy = 5.0;
  EXPECT_NEAR(qualityChangePart(q, ref, 2.0), 1.08 / 6.2, 1e-12);
  // Through update(): the reference keeps mean and spread of the previous K figures.
  ReliabilityOptions o;
  o.window_k = 4;
  ReliabilityWeights rw(o);
  ReliabilityInput in;
  for (double d : {0.40, 0.48, 0.40, 0.48}) {
    in.quality.degeneracy = d;
    rw.update("stereo", in);
  }
  in.quality.degeneracy = 0.50;  // mean 0.44, sd 0.0462: within 2 sd
  EXPECT_DOUBLE_EQ(rw.update("stereo", in).quality, 0.0);
  in.quality.degeneracy = 1.0;  // reference (0.48, 0.40, 0.48, 0.50): mean 0.465, sd 0.0443
  EXPECT_NEAR(rw.update("stereo", in).quality, 1.0 - 0.465 - 2.0 * 0.044347115652166, 1e-9);
  o.change_z = 11.0;
  EXPECT_NE(o.validate(), "");
  o.change_z = kNaN;
  EXPECT_NE(o.validate(), "");
}

TEST(FusionReliabilityWeights, GlareCueFromSaturatedShare) {
  // The fusion's default threshold is the visual front-end's glare threshold.
  EXPECT_DOUBLE_EQ(kDefaultGlareSaturatedShare, visual::kMaxSaturatedShare);
  EXPECT_DOUBLE_EQ(ReliabilityOptions().glare_saturated_share, visual::kMaxSaturatedShare);
  // ... and the cfg's default (score_glare_saturated_share), which from() carries over.
  AdaptiveFusionOptions cfg;
  EXPECT_DOUBLE_EQ(ReliabilityOptions::from(cfg).glare_saturated_share, kDefaultGlareSaturatedShare);
  cfg.score_glare_saturated_share = 0.4;
  EXPECT_DOUBLE_EQ(ReliabilityOptions::from(cfg).glare_saturated_share, 0.4);
  EXPECT_DOUBLE_EQ(glareCue(-1.0, 0.15), 0.0);   // n/a (LiDAR, old logs)
  EXPECT_DOUBLE_EQ(glareCue(kNaN, 0.15), 0.0);
  EXPECT_DOUBLE_EQ(glareCue(0.03, 0.15), 0.0);   // a clean indoor frame (lamps)
  EXPECT_DOUBLE_EQ(glareCue(0.15, 0.15), 0.0);   // at the threshold
  EXPECT_NEAR(glareCue(0.21, 0.15), 0.4, 1e-12);  // the weakest 0.8 glare
  EXPECT_DOUBLE_EQ(glareCue(0.30, 0.15), 1.0);
  EXPECT_DOUBLE_EQ(glareCue(0.90, 0.15), 1.0);   // clamped
  EXPECT_DOUBLE_EQ(glareCue(0.5, 0.0), 0.0);     // no threshold: no cue
  QualityFigures q;
  q.saturated_share = 0.27;
  const QualityReferences none;
  EXPECT_NEAR(qualityChangePart(q, none, 2.0), 0.8, 1e-12);  // absolute: needs no reference
  EXPECT_NEAR(qualityChangePart(q, none, 2.0, 0.25), 0.08, 1e-12);

  // Through the weights: a camera in glare loses weight against a clean LiDAR at the same
  // (consistent) innovations; the option moves the threshold and is validated.
  ReliabilityWeights rw;
  ReliabilityInput cam = innovation(6.0);
  cam.quality.saturated_share = 0.27;
  const ScoreParts p = cameraBesideLidar(&rw, cam);
  EXPECT_NEAR(p.quality, 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(p.failure, 0.0);  // not yet past the cue's range (see ImageFailure...)
  // S_cam = 0.8, S_lidar = 0: w = 2 e^-0.8 / (1 + e^-0.8) = 0.62 and 2 / (1 + e^-0.8) = 1.38.
  EXPECT_NEAR(rw.weight("cam"), 2.0 * std::exp(-0.8) / (1.0 + std::exp(-0.8)), 1e-12);
  EXPECT_NEAR(rw.weight("lidar"), 2.0 / (1.0 + std::exp(-0.8)), 1e-12);
  expectThresholdOption(&ReliabilityOptions::glare_saturated_share, 0.5, cam);
}

TEST(FusionReliabilityWeights, BlurCueFromSharpness) {
  // The fusion's default threshold is the visual front-end's blur threshold.
  EXPECT_DOUBLE_EQ(kDefaultBlurMinVariance, visual::kMinBlurVariance);
  EXPECT_DOUBLE_EQ(ReliabilityOptions().blur_min_variance, visual::kMinBlurVariance);
  AdaptiveFusionOptions cfg;  // score_blur_min_variance
  EXPECT_DOUBLE_EQ(ReliabilityOptions::from(cfg).blur_min_variance, kDefaultBlurMinVariance);
  cfg.score_blur_min_variance = 50.0;
  EXPECT_DOUBLE_EQ(ReliabilityOptions::from(cfg).blur_min_variance, 50.0);
  EXPECT_DOUBLE_EQ(blurCue(-1.0, 30.0), 0.0);    // n/a (LiDAR, a dropped frame)
  EXPECT_DOUBLE_EQ(blurCue(kNaN, 30.0), 0.0);
  EXPECT_DOUBLE_EQ(blurCue(115.0, 30.0), 0.0);   // the corridor's plainest clean view
  EXPECT_DOUBLE_EQ(blurCue(30.0, 30.0), 0.0);    // at the threshold
  EXPECT_NEAR(blurCue(24.0, 30.0), 0.4, 1e-12);  // (30 - 24) / 15
  EXPECT_DOUBLE_EQ(blurCue(15.0, 30.0), 1.0);    // half the threshold
  EXPECT_DOUBLE_EQ(blurCue(2.0, 30.0), 1.0);     // an outdoor view under the 4 px blur
  EXPECT_DOUBLE_EQ(blurCue(0.0, 30.0), 1.0);
  EXPECT_DOUBLE_EQ(blurCue(2.0, 0.0), 0.0);      // no threshold: no cue
  QualityFigures q;
  q.blur = 27.0;
  const QualityReferences none;
  EXPECT_NEAR(qualityChangePart(q, none, 2.0), 0.2, 1e-12);  // absolute: needs no reference
  EXPECT_DOUBLE_EQ(qualityChangePart(q, none, 2.0, kDefaultGlareSaturatedShare, 20.0), 0.0);
  q.saturated_share = 0.27;  // glare and blur add up
  EXPECT_NEAR(qualityChangePart(q, none, 2.0), 0.8 + 0.2, 1e-12);

  // Through the weights: a blurred camera loses weight against a LiDAR at the same
  // (consistent) innovations.
  ReliabilityWeights rw;
  ReliabilityInput cam = innovation(6.0);
  cam.quality.blur = 18.0;  // cue 0.8
  EXPECT_NEAR(cameraBesideLidar(&rw, cam).quality, 0.8, 1e-12);
  EXPECT_NEAR(rw.weight("cam"), 2.0 * std::exp(-0.8) / (1.0 + std::exp(-0.8)), 1e-12);
  cam.quality.blur = 2.0;
  expectThresholdOption(&ReliabilityOptions::blur_min_variance, 1.0, cam);
  ReliabilityOptions o;
  o.blur_min_variance = std::numeric_limits<double>::infinity();
  EXPECT_NE(o.validate(), "");
}

TEST(FusionReliabilityWeights, ImageFailurePastTheCuesRange) {
  QualityFigures q;  // nothing available (a LiDAR)
  EXPECT_FALSE(imageFailure(q, 0.15, 30.0));
  q.saturated_share = 0.29;
  EXPECT_FALSE(imageFailure(q, 0.15, 30.0));  // glare cue 0.93
  q.saturated_share = 0.30;
  EXPECT_TRUE(imageFailure(q, 0.15, 30.0));   // twice the threshold: cue 1
  EXPECT_FALSE(imageFailure(q, 0.0, 30.0));   // no threshold: no cue
  q = QualityFigures();
  q.blur = 16.0;
  EXPECT_FALSE(imageFailure(q, 0.15, 30.0));  // blur cue 0.93
  q.blur = 15.0;
  EXPECT_TRUE(imageFailure(q, 0.15, 30.0));   // half the threshold: cue 1
  q.blur = kNaN;
  EXPECT_FALSE(imageFailure(q, 0.15, 30.0));

  // Through the weights: outdoor_park's 4 px blur (sharpness ~2) is Q 1 and F 1, so
  // S_cam = 1 + 5 = 6 against a clean LiDAR: w = 2 e^-6 / (1 + e^-6) = 0.005, held at
  // min_weight 0.01; glare past twice its threshold alike.
  for (int glare = 0; glare < 2; ++glare) {
    ReliabilityWeights rw;
    ReliabilityInput cam = innovation(6.0);
    if (glare) {
      cam.quality.saturated_share = 0.5;
    } else {
      cam.quality.blur = 2.0;
    }
    const ScoreParts p = cameraBesideLidar(&rw, cam);
    EXPECT_DOUBLE_EQ(p.quality, 1.0);
    EXPECT_DOUBLE_EQ(p.failure, 1.0);
    EXPECT_DOUBLE_EQ(p.raw, 6.0);
    EXPECT_DOUBLE_EQ(rw.weight("cam"), ReliabilityOptions().min_weight);
    // A frame the front-end called invalid carries F for that, and no image cue at all.
    cam.invalid = true;
    const ScoreParts inv = rw.update("cam", cam);
    EXPECT_DOUBLE_EQ(inv.quality, 0.0);
    EXPECT_DOUBLE_EQ(inv.failure, 1.0);
  }
}

TEST(FusionReliabilityWeights, SoftmaxRescaledToSensorCount) {
  const std::vector<double> equal = softmaxWeights({2.0, 2.0, 2.0}, 1.0, 0.01);
  for (double w : equal) EXPECT_DOUBLE_EQ(w, 1.0);  // equal scores: exactly 1
  // S = {0, ln 2}: exp terms 1 and 1/2, N = 2 -> 4/3 and 2/3.
  const std::vector<double> w = softmaxWeights({0.0, std::log(2.0)}, 1.0, 0.0);
  EXPECT_NEAR(w[0], 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(w[1], 2.0 / 3.0, 1e-12);
  // alpha = 2 doubles the gap: exp terms 1 and 1/4 -> 1.6 and 0.4.
  const std::vector<double> w2 = softmaxWeights({0.0, std::log(2.0)}, 2.0, 0.0);
  EXPECT_NEAR(w2[0], 1.6, 1e-12);
  EXPECT_NEAR(w2[1], 0.4, 1e-12);
  // Lower bound, non-finite scores, huge scores (no overflow), alpha 0, empty.
  const std::vector<double> lb = softmaxWeights({0.0, 100.0}, 1.0, 0.01);
  EXPECT_NEAR(lb[0], 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(lb[1], 0.01);
  const std::vector<double> nf = softmaxWeights({1e300, kNaN, 0.0}, 1.0, 0.05);
  EXPECT_DOUBLE_EQ(nf[0], 0.05);
  EXPECT_DOUBLE_EQ(nf[1], 0.05);
  EXPECT_NEAR(nf[2], 3.0, 1e-12);
  const std::vector<double> big = softmaxWeights({1e5, 1e5}, 20.0, 0.0);
  EXPECT_DOUBLE_EQ(big[0], 1.0);
  for (double v : softmaxWeights({0.0, 5.0}, 0.0, 0.01)) EXPECT_DOUBLE_EQ(v, 1.0);
  EXPECT_TRUE(softmaxWeights({}, 1.0, 0.01).empty());
}

TEST(FusionReliabilityWeights, SmoothingWithTemporalPrior) {
  ReliabilityOptions o;
  o.window_k = 2;
  o.temporal_prior = 0.5;
  ReliabilityWeights rw(o);
  // raw 2, mean_K 2, first step: smoothed = 2.
  ScoreParts p = rw.update("lidar", innovation(18.0));
  EXPECT_DOUBLE_EQ(p.mahalanobis, 2.0);
  EXPECT_DOUBLE_EQ(p.raw, 2.0);
  EXPECT_DOUBLE_EQ(p.smoothed, 2.0);
  // raw 0, mean_K {2, 0} = 1: 0.5 * 2 + 0.5 * 1 = 1.5.
  p = rw.update("lidar", innovation(6.0));
  EXPECT_DOUBLE_EQ(p.raw, 0.0);
  EXPECT_DOUBLE_EQ(p.smoothed, 1.5);
  // raw 4, mean_K {0, 4} = 2: 0.5 * 1.5 + 0.5 * 2 = 1.75.
  p = rw.update("lidar", innovation(30.0));
  EXPECT_DOUBLE_EQ(p.smoothed, 1.75);
  // gated, no innovation: raw = g_f * 1 = 5, mean_K {4, 5} = 4.5: 0.875 + 2.25 = 3.125.
  ReliabilityInput gated;
  gated.gated = true;
  p = rw.update("lidar", gated);
  EXPECT_DOUBLE_EQ(p.failure, 1.0);
  EXPECT_DOUBLE_EQ(p.raw, 5.0);
  EXPECT_DOUBLE_EQ(p.smoothed, 3.125);
  EXPECT_DOUBLE_EQ(rw.score("lidar"), 3.125);
  EXPECT_DOUBLE_EQ(rw.parts("lidar").raw, 5.0);
}

TEST(FusionReliabilityWeights, QualityReferenceFollowsTheSensor) {
  ReliabilityOptions o;
  o.window_k = 3;
  o.change_z = 0.0;  // the plain change (the dead zone has its own test)
  ReliabilityWeights rw(o);
  ReliabilityInput in;
  in.quality.entropy = 7.0;
  in.quality.inlier_ratio = 0.9;
  EXPECT_DOUBLE_EQ(rw.update("cam", in).quality, 0.0);  // no reference yet
  in.quality.entropy = 5.0;
  EXPECT_NEAR(rw.update("cam", in).quality, 2.0 / 7.0, 1e-12);
  in.quality.entropy = 6.0;  // reference mean(7, 5) = 6
  EXPECT_DOUBLE_EQ(rw.update("cam", in).quality, 0.0);
  ReliabilityInput bad = in;  // an invalid frame: no Q, F = 1, not in the reference
  bad.invalid = true;
  bad.quality.entropy = 0.0;
  ScoreParts p = rw.update("cam", bad);
  EXPECT_DOUBLE_EQ(p.quality, 0.0);
  EXPECT_DOUBLE_EQ(p.failure, 1.0);
  in.quality.entropy = 3.0;  // reference mean(7, 5, 6) = 6 -> drop 0.5
  EXPECT_NEAR(rw.update("cam", in).quality, 0.5, 1e-12);
}

TEST(FusionReliabilityWeights, FailureFlagsAndExtraPenalty) {
  ReliabilityWeights rw;
  ReliabilityInput in = innovation(6.0);
  in.quality.dropout_count = 2;
  EXPECT_DOUBLE_EQ(rw.update("a", in).failure, 1.0);
  in = innovation(6.0);
  in.timeout = true;
  EXPECT_DOUBLE_EQ(rw.update("b", in).failure, 1.0);
  in = innovation(6.0);
  in.extra_penalty = 2.0;
  ScoreParts p = rw.update("c", in);
  EXPECT_DOUBLE_EQ(p.failure, 0.0);
  EXPECT_DOUBLE_EQ(p.raw, 2.0);
  in.extra_penalty = kNaN;
  EXPECT_DOUBLE_EQ(rw.update("d", in).raw, 0.0);
}

TEST(FusionReliabilityWeights, WeightsAcrossSensors) {
  ReliabilityWeights rw;
  for (int k = 0; k < 20; ++k) {
    rw.update("lidar", innovation(6.0));
    rw.update("stereo", innovation(6.0));
  }
  EXPECT_DOUBLE_EQ(rw.weight("lidar"), 1.0);  // consistent sensors fuse as plain IC weighting
  EXPECT_DOUBLE_EQ(rw.weight("stereo"), 1.0);
  EXPECT_DOUBLE_EQ(rw.weight("unknown"), 1.0);
  // A third sensor 3 sigma off every step: constant raw 8 -> smoothed exactly 8.
  for (int k = 0; k < 20; ++k) rw.update("odom", innovation(54.0));
  EXPECT_DOUBLE_EQ(rw.score("odom"), 8.0);
  const double e = std::exp(-8.0);
  EXPECT_NEAR(rw.weight("lidar"), 3.0 / (2.0 + e), 1e-12);
  EXPECT_DOUBLE_EQ(rw.weight("odom"), 0.01);  // 3e/(2+e) = 5e-4 < min_weight
  const auto all = rw.weights();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_DOUBLE_EQ(all.at("stereo"), all.at("lidar"));
  rw.remove("odom");
  EXPECT_DOUBLE_EQ(rw.weight("lidar"), 1.0);

  ReliabilityOptions off;
  off.enabled = false;
  ReliabilityWeights fixed(off);
  fixed.update("lidar", innovation(6.0));
  fixed.update("odom", innovation(600.0));
  EXPECT_DOUBLE_EQ(fixed.weight("odom"), 1.0);
  EXPECT_DOUBLE_EQ(fixed.weights().at("lidar"), 1.0);
  EXPECT_GT(fixed.score("odom"), 0.0);  // scores still reported
}

TEST(FusionReliabilityWeights, SubsetsAndCap) {
  ReliabilityWeights rw;
  for (int k = 0; k < 5; ++k) {
    rw.update("lidar", innovation(6.0));
    rw.update("stereo", innovation(6.0));
    rw.update("odom", innovation(54.0));  // S = 8
  }
  // All three: the good ones are boosted to 3 / (2 + e^-8).
  EXPECT_NEAR(rw.weights().at("stereo"), 3.0 / (2.0 + std::exp(-8.0)), 1e-12);
  // Softmax over the sensors actually fused (odom left out): plain 1.
  const auto fused = rw.weights({"lidar", "stereo", "lidar"});
  ASSERT_EQ(fused.size(), 2u);
  EXPECT_DOUBLE_EQ(fused.at("lidar"), 1.0);
  EXPECT_DOUBLE_EQ(fused.at("stereo"), 1.0);
  EXPECT_DOUBLE_EQ(rw.weights({"lidar", "new"}).at("new"), 1.0);  // unseen: score 0
  // Cap at 1: nobody is trusted beyond its covariance.
  ReliabilityOptions o;
  o.max_weight = 1.0;
  EXPECT_EQ(o.validate(), "");
  rw.setOptions(o);
  EXPECT_DOUBLE_EQ(rw.weight("lidar"), 1.0);
  EXPECT_DOUBLE_EQ(rw.weight("odom"), 0.01);
  const std::vector<double> capped = softmaxWeights({0.0, std::log(2.0)}, 1.0, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(capped[0], 1.0);
  EXPECT_NEAR(capped[1], 2.0 / 3.0, 1e-12);
  o.max_weight = 0.5;
  EXPECT_NE(o.validate(), "");
}

TEST(FusionReliabilityWeights, ConsistentSensorScoresNearZero) {
  // For X ~ chi2(k): E[(X - k)^+] = 2 k f_k(k), so E[M] = E[max(0, X/6 - 1)] = 2 f_6(6)
  // = 2 * 6^2 e^-3 / (2^3 Gamma(3)) = 4.5 e^-3 = 0.2240. Deterministic chi2(6) draws: the sum of
  // three -2 log(U) (each chi2(2)) from a fixed LCG.
  std::uint64_t state = 12345;
  auto uniform = [&state]() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state >> 11) + 0.5) / 9007199254740992.0;
  };
  double sum = 0.0;
  const int n = 50000;
  for (int k = 0; k < n; ++k) {
    double d2 = 0.0;
    for (int j = 0; j < 3; ++j) d2 += -2.0 * std::log(uniform());
    sum += mahalanobisPart(d2, 6);
  }
  EXPECT_NEAR(sum / n, 4.5 * std::exp(-3.0), 0.01);
}

TEST(FusionReliabilityWeights, OptionsFromFusionCfg) {
  AdaptiveFusionOptions a;
  a.alpha = 2.5;
  a.window_k = 7;
  const ReliabilityOptions r = ReliabilityOptions::from(a);
  EXPECT_DOUBLE_EQ(r.alpha, 2.5);
  EXPECT_EQ(r.window_k, 7);
  EXPECT_EQ(r.validate(), "");
  EXPECT_FALSE(ReliabilityOptions::from(a.staticFusion()).enabled);
  // The cap: the struct's own default is the paper's formula (none), the cfg's is 1.
  EXPECT_TRUE(std::isinf(ReliabilityOptions().max_weight));
  EXPECT_DOUBLE_EQ(r.max_weight, 1.0);
  a.max_weight = 100.0;
  EXPECT_DOUBLE_EQ(ReliabilityOptions::from(a).max_weight, 100.0);
  ReliabilityOptions bad;
  bad.alpha = -1.0;
  EXPECT_NE(bad.validate(), "");
}
