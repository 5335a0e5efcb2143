// Eq. 7: complexity cues, C_t, beta and the covariance inflation.
#include "dynamic_fusion_slam/core/fusion/environment_complexity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace dynamic_fusion_slam::core;

TEST(FusionEnvironmentComplexity, BetaHandComputed) {
  EXPECT_DOUBLE_EQ(complexityBeta(0.5, 5.0, 0.5), 0.5);
  EXPECT_NEAR(complexityBeta(0.0, 5.0, 0.5), 1.0 / (1.0 + std::exp(2.5)), 1e-15);  // 0.07586
  EXPECT_NEAR(complexityBeta(1.0, 5.0, 0.5), 1.0 / (1.0 + std::exp(-2.5)), 1e-15);  // 0.92414
  EXPECT_DOUBLE_EQ(complexityBeta(0.3, 0.0, 0.5), 0.5);  // kappa 0: flat
  const double tiny = complexityBeta(0.0, 1e6, 0.5);     // no overflow either way
  const double one = complexityBeta(1.0, 1e6, 0.5);
  EXPECT_TRUE(std::isfinite(tiny));
  EXPECT_GE(tiny, 0.0);
  EXPECT_DOUBLE_EQ(one, 1.0);
}

TEST(FusionEnvironmentComplexity, OneFrameHandComputed) {
  EnvironmentComplexity ec;
  QualityFigures q;
  q.coverage = 0.6;         // c_f = 0.4
  q.inlier_ratio = 0.8;     // c_m = 0.2
  q.degeneracy = 0.3;       // c_g = 0.3 (eigenvalues filled: available)
  q.hessian_eigenvalues = {{1, 2, 3, 4, 5, 6}};
  ec.add(q);                // illumination: n/a
  const ComplexityCues c = ec.evaluate();
  EXPECT_NEAR(c.feature, 0.4, 1e-12);
  EXPECT_NEAR(c.motion, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(c.illumination, -1.0);
  EXPECT_NEAR(c.geometry, 0.3, 1e-12);
  EXPECT_NEAR(c.complexity, 0.3, 1e-12);  // (0.4 + 0.2 + 0.3) / 3
  const double beta = 1.0 / (1.0 + std::exp(1.0));  // kappa (C - C0) = -1
  EXPECT_NEAR(c.beta, beta, 1e-12);
  EXPECT_NEAR(c.inflation, 1.0 + 3.0 * beta, 1e-12);  // 1.8068
  EXPECT_NEAR(ec.inflation(), 1.0 + 3.0 * beta, 1e-12);
}

TEST(FusionEnvironmentComplexity, WindowWithIlluminationAndFallbackCues) {
  EnvironmentComplexity ec;
  QualityFigures q;
  q.feature_count = 75;     // no coverage: 1 - 75/150 = 0.5
  q.tracked_count = 60;     // no inlier ratio: 1 - 60/75 = 0.2
  q.illumination_mean = 100.0;
  ec.add(q);                // degeneracy 0 with zero eigenvalues: geometry n/a
  EXPECT_DOUBLE_EQ(ec.evaluate().illumination, -1.0);  // one frame: no spread yet
  q.illumination_mean = 140.0;
  ec.add(q);
  const ComplexityCues c = ec.evaluate();
  EXPECT_NEAR(c.feature, 0.5, 1e-12);
  EXPECT_NEAR(c.motion, 0.2, 1e-12);
  EXPECT_NEAR(c.illumination, 20.0 / 32.0, 1e-12);  // population std of {100, 140} = 20
  EXPECT_DOUBLE_EQ(c.geometry, -1.0);
  const double C = (0.5 + 0.2 + 0.625) / 3.0;
  EXPECT_NEAR(c.complexity, C, 1e-12);
  const double beta = 1.0 / (1.0 + std::exp(-5.0 * (C - 0.5)));  // 0.42760
  EXPECT_NEAR(c.beta, beta, 1e-12);
  EXPECT_NEAR(c.inflation, 1.0 + 3.0 * beta, 1e-12);              // 2.28279
}

TEST(FusionEnvironmentComplexity, SlidingWindowForgets) {
  ComplexityOptions o;
  o.window = 2;
  EnvironmentComplexity ec(o);
  QualityFigures hard;
  hard.coverage = 0.0;
  QualityFigures easy;
  easy.coverage = 1.0;
  ec.add(hard);
  ec.add(easy);
  EXPECT_NEAR(ec.evaluate().feature, 0.5, 1e-12);
  ec.add(easy);
  EXPECT_EQ(ec.frames(), 2);
  EXPECT_NEAR(ec.evaluate().feature, 0.0, 1e-12);
}

TEST(FusionEnvironmentComplexity, NothingAvailableBadInputAndDisabled) {
  EnvironmentComplexity ec;
  EXPECT_DOUBLE_EQ(ec.evaluate().complexity, 0.0);  // empty window
  QualityFigures q;
  q.coverage = std::numeric_limits<double>::quiet_NaN();
  q.inlier_ratio = std::numeric_limits<double>::infinity();
  q.illumination_mean = std::numeric_limits<double>::quiet_NaN();
  q.degeneracy = std::numeric_limits<double>::quiet_NaN();
  ec.add(q);
  const ComplexityCues c = ec.evaluate();
  EXPECT_DOUBLE_EQ(c.complexity, 0.0);
  EXPECT_NEAR(c.beta, 1.0 / (1.0 + std::exp(2.5)), 1e-15);  // beta(0) > 0, as Eq. 7 says
  EXPECT_NEAR(c.inflation, 1.0 + 3.0 / (1.0 + std::exp(2.5)), 1e-12);

  ComplexityOptions off = ComplexityOptions::from(AdaptiveFusionOptions().staticFusion());
  EXPECT_FALSE(off.enabled);
  EXPECT_EQ(off.validate(), "");
  EnvironmentComplexity none(off);
  QualityFigures dark;
  dark.coverage = 0.0;
  none.add(dark);
  EXPECT_DOUBLE_EQ(none.inflation(), 1.0);
  EXPECT_GT(none.evaluate().beta, 0.5);  // still reported
  ComplexityOptions bad;
  bad.weight_feature = bad.weight_motion = bad.weight_illumination = bad.weight_geometry = 0.0;
  EXPECT_NE(bad.validate(), "");
}

TEST(FusionEnvironmentComplexity, CueWeightsAndNormalisationsFromFusionCfg) {
  AdaptiveFusionOptions a;
  const ComplexityOptions def = ComplexityOptions::from(a);  // the cfg's defaults are the struct's
  EXPECT_DOUBLE_EQ(def.weight_feature, ComplexityOptions().weight_feature);
  EXPECT_DOUBLE_EQ(def.weight_geometry, ComplexityOptions().weight_geometry);
  EXPECT_DOUBLE_EQ(def.feature_reference, ComplexityOptions().feature_reference);
  EXPECT_DOUBLE_EQ(def.illumination_std_full, ComplexityOptions().illumination_std_full);
  a.complexity_weight_feature = 1.0;
  a.complexity_weight_motion = a.complexity_weight_illumination = a.complexity_weight_geometry = 0.0;
  a.complexity_feature_reference = 300.0;
  a.complexity_illumination_std = 16.0;
  const ComplexityOptions o = ComplexityOptions::from(a);
  EXPECT_EQ(o.validate(), "");
  EXPECT_DOUBLE_EQ(o.weight_feature, 1.0);
  EXPECT_DOUBLE_EQ(o.weight_motion, 0.0);
  EXPECT_DOUBLE_EQ(o.feature_reference, 300.0);
  EXPECT_DOUBLE_EQ(o.illumination_std_full, 16.0);
  // The feature cue alone: a frame with 40% coverage gives C = 0.6 whatever the other cues.
  EnvironmentComplexity ec(o);
  QualityFigures q;
  q.coverage = 0.4;
  q.illumination_mean = 20.0;
  ec.add(q);
  EXPECT_NEAR(ec.evaluate().complexity, 0.6, 1e-12);
}
