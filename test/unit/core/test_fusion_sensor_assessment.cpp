// The per-measurement adaptive decisions: consistent sensors are accepted at weight 1, an
// outlier is gated, a sensor cannot be gated for ever, a failing sensor loses its weight and
// its health, complexity inflates the covariance, the switches turn each part off, and a
// healthy camera dominated by its own noise is not penalised by Eq. 6.
#include "dynamic_fusion_slam/core/fusion/sensor_assessment.h"

#include <gtest/gtest.h>

#include <random>

using namespace dynamic_fusion_slam::core;

namespace {

AssessmentInput input(const std::string& id, double t, const Eigen::VectorXd& nu) {
  AssessmentInput in;
  in.sensor_id = id;
  in.kind = SensorKind::Lidar;
  in.t = t;
  in.innovation = nu;
  in.covariance = Eigen::MatrixXd::Identity(6, 6);
  return in;
}

Eigen::VectorXd draw(std::mt19937& rng, double sigma = 1.0) {
  std::normal_distribution<double> n(0.0, sigma);
  Eigen::VectorXd v(6);
  for (int i = 0; i < 6; ++i) v[i] = n(rng);
  return v;
}

}  // namespace

TEST(SensorAssessment, ConsistentSensorsKeepWeightOne) {
  SensorAssessment a{AdaptiveFusionOptions()};
  std::mt19937 rng(1);
  int accepted = 0;
  for (int k = 0; k < 100; ++k) {
    for (const char* id : {"lidar", "stereo"}) {
      const AssessmentResult r = a.assess(input(id, 0.1 * k, draw(rng)), FusionMode::Normal);
      accepted += r.accept ? 1 : 0;
      EXPECT_GE(r.covariance_scale, 1.0);
    }
  }
  EXPECT_GE(accepted, 195);  // gate at 3 sigma of sqrt(tr): essentially nothing refused
  EXPECT_NEAR(a.weight("lidar"), 1.0, 0.15);
  EXPECT_NEAR(a.weight("stereo"), 1.0, 0.15);
  EXPECT_EQ(a.state("lidar"), SensorState::Healthy);
}

TEST(SensorAssessment, OutlierIsGatedButNeverLockedOut) {
  AdaptiveFusionOptions x;
  x.gate_max_consecutive = 3;
  SensorAssessment a(x);
  std::mt19937 rng(2);
  for (int k = 0; k < 20; ++k) a.assess(input("lidar", 0.1 * k, draw(rng)), FusionMode::Normal);
  Eigen::VectorXd big = Eigen::VectorXd::Constant(6, 20.0);
  AssessmentResult r = a.assess(input("lidar", 2.0, big), FusionMode::Normal);
  EXPECT_TRUE(r.gated);
  EXPECT_FALSE(r.accept);
  EXPECT_GT(r.mahalanobis_sq, 1000.0);
  // Three in a row refused, the fourth let through (the re-anchoring limit takes over).
  r = a.assess(input("lidar", 2.1, big), FusionMode::Normal);
  r = a.assess(input("lidar", 2.2, big), FusionMode::Normal);
  EXPECT_TRUE(r.gated);
  r = a.assess(input("lidar", 2.3, big), FusionMode::Normal);
  EXPECT_FALSE(r.gated);
  EXPECT_TRUE(r.gate_bypassed);
  EXPECT_TRUE(r.accept);
  // gate_max_consecutive 1: the second of two in a row already goes through.
  x.gate_max_consecutive = 1;
  SensorAssessment one(x);
  for (int k = 0; k < 20; ++k) one.assess(input("lidar", 0.1 * k, draw(rng)), FusionMode::Normal);
  EXPECT_TRUE(one.assess(input("lidar", 2.0, big), FusionMode::Normal).gated);
  EXPECT_TRUE(one.assess(input("lidar", 2.1, big), FusionMode::Normal).gate_bypassed);
  // In conservative mode the gate is bypassed at once.
  x.gate_max_consecutive = 3;
  SensorAssessment c(x);
  for (int k = 0; k < 5; ++k) c.assess(input("lidar", 0.1 * k, draw(rng)), FusionMode::Normal);
  EXPECT_TRUE(c.assess(input("lidar", 1.0, big), FusionMode::Conservative).accept);
}

TEST(SensorAssessment, FailingSensorLosesWeightAndHealth) {
  SensorAssessment a{AdaptiveFusionOptions()};
  std::mt19937 rng(3);
  for (int k = 0; k < 30; ++k) {
    a.assess(input("lidar", 0.1 * k, draw(rng)), FusionMode::Normal);
    a.assess(input("stereo", 0.1 * k, draw(rng)), FusionMode::Normal);
  }
  // Stereo starts failing: invalid frames (darkness) with dropouts.
  for (int k = 30; k < 45; ++k) {
    a.assess(input("lidar", 0.1 * k, draw(rng)), FusionMode::Normal);
    AssessmentInput bad = input("stereo", 0.1 * k, Eigen::VectorXd());
    bad.valid = false;
    bad.quality.dropout_count = 1;
    EXPECT_FALSE(a.assess(bad, FusionMode::Normal).accept);
  }
  EXPECT_LT(a.weight("stereo"), 0.1);
  EXPECT_NEAR(a.weight("lidar"), 1.0, 0.05);  // capped at max_weight = 1
  EXPECT_EQ(a.state("stereo"), SensorState::Failed);
  SensorStatus st;
  st.sensor_id = "stereo";
  a.fillStatus(&st);
  EXPECT_EQ(st.state, SensorState::Failed);
  EXPECT_GT(st.score_failure, 0.5);
  EXPECT_GT(st.dropout_term, 0.0);
  // With lidar alone the translation is still observed: not conservative.
  std::map<std::string, SensorObservability> obs;
  EXPECT_NE(a.decideMode(obs), FusionMode::Conservative);
}

TEST(SensorAssessment, LostSensorsMakeTheModeConservative) {
  SensorAssessment a{AdaptiveFusionOptions()};
  std::mt19937 rng(4);
  for (int k = 0; k < 10; ++k) a.assess(input("lidar", 0.1 * k, draw(rng)), FusionMode::Normal);
  std::map<std::string, SensorObservability> obs;
  EXPECT_EQ(a.decideMode(obs), FusionMode::Normal);
  a.tick(0.9 + 1.0);  // 1 s without lidar: timeout -> Failed
  EXPECT_EQ(a.state("lidar"), SensorState::Failed);
  EXPECT_EQ(a.decideMode(obs), FusionMode::Conservative);
  EXPECT_EQ(a.weight("lidar"), 0.0);
  // A degenerate lidar (corridor) alone does not observe the translation either.
  SensorAssessment b{AdaptiveFusionOptions()};
  b.assess(input("lidar", 0.0, draw(rng)), FusionMode::Normal);
  obs["lidar"].degeneracy = 0.9;
  obs["lidar"].degenerate_direction = Vec3::UnitX();
  EXPECT_EQ(b.decideMode(obs), FusionMode::Conservative);
  EXPECT_EQ(b.lastDecision().observed_rank, 2);
}

TEST(SensorAssessment, ComplexityInflatesAndSwitchesTurnItOff) {
  QualityFigures dark;
  dark.feature_count = 5;
  dark.coverage = 0.05;
  dark.illumination_mean = 10.0;
  AdaptiveFusionOptions o;
  SensorAssessment a(o);
  std::mt19937 rng(5);
  AssessmentResult r;
  for (int k = 0; k < 20; ++k) {
    AssessmentInput in = input("stereo", 0.05 * k, draw(rng));
    in.kind = SensorKind::Stereo;
    in.quality = dark;
    in.quality.illumination_mean = k % 2 ? 10.0 : 120.0;  // flickering light
    r = a.assess(in, FusionMode::Normal);
  }
  EXPECT_GT(r.covariance_scale, 2.0);
  // Static fusion: no inflation, no gate, weights 1.
  SensorAssessment s(o.staticFusion());
  for (int k = 0; k < 20; ++k) {
    AssessmentInput in = input("stereo", 0.05 * k, Eigen::VectorXd::Constant(6, 50.0));
    in.quality = dark;
    r = s.assess(in, FusionMode::Normal);
    EXPECT_TRUE(r.accept);
    EXPECT_DOUBLE_EQ(r.covariance_scale, 1.0);
  }
  EXPECT_DOUBLE_EQ(s.weight("stereo"), 1.0);
  EXPECT_EQ(s.state("stereo"), SensorState::Healthy);
}

TEST(SensorAssessment, ANoisyButHealthyCameraKeepsItsWeightWhenTheSharesAreKnown) {
  // A common prediction error x (covariance P = I) in every innovation; the LiDAR and the
  // wheels are precise (R = 0.09 I), the camera is healthy but vague (R = 25 I). Its
  // innovations carry little information about the others' (below tau), as its covariance
  // says; with the prediction shares that is not held against it (Eq. 6), without them it is.
  auto meanCameraWeight = [](bool with_shares) {
    SensorAssessment a{AdaptiveFusionOptions()};
    std::mt19937 rng(3);
    const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(6, 6);
    const std::map<std::string, double> noise = {{"lidar", 0.3}, {"wheels", 0.3}, {"camera", 5.0}};
    double sum = 0.0;
    int n = 0;
    double floor = -1.0;
    for (int k = 0; k < 200; ++k) {
      const Eigen::VectorXd x = draw(rng);
      std::map<std::string, InnovationSample> step;
      for (const auto& kv : noise) {
        AssessmentInput in = input(kv.first, 0.1 * k, x + draw(rng, kv.second));
        in.covariance = P + Eigen::MatrixXd::Identity(6, 6) * kv.second * kv.second;
        a.assess(in, FusionMode::Normal);
        step[kv.first].innovation = in.innovation;
        if (with_shares) step[kv.first].prediction_share = predictionShare(P, in.covariance);
      }
      a.endStep(step);
      if (k < 50) continue;
      sum += a.weight("camera");
      ++n;
      SensorStatus st;
      st.sensor_id = "camera";
      a.fillStatus(&st);
      floor = st.mutual_information_floor;
      EXPECT_LT(st.mutual_information, 0.2);
    }
    return std::make_pair(sum / n, floor);
  };
  const auto with = meanCameraWeight(true);
  const auto without = meanCameraWeight(false);
  EXPECT_GT(with.first, 0.9);
  EXPECT_LT(without.first, 0.7);
  EXPECT_DOUBLE_EQ(with.second, 0.0);    // nothing a 30-step estimate could show
  EXPECT_DOUBLE_EQ(without.second, -1.0);  // not known
}
