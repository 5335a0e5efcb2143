// The estimator status helpers: state and mode names, the status entry of a sensor, and the
// alerts the fusion nodelet's /diagnostics entry raises to WARN.
#include "dynamic_fusion_slam/core/fusion/estimator.h"

#include <gtest/gtest.h>

#include <string>

using namespace dynamic_fusion_slam::core;

TEST(FusionStatus, Names) {
  EXPECT_STREQ(sensorStateName(SensorState::Healthy), "healthy");
  EXPECT_STREQ(sensorStateName(SensorState::Degraded), "degraded");
  EXPECT_STREQ(sensorStateName(SensorState::Failed), "failed");
  EXPECT_STREQ(sensorStateName(SensorState::Recovering), "recovering");
  EXPECT_STREQ(fusionModeName(FusionMode::Normal), "normal");
  EXPECT_STREQ(fusionModeName(FusionMode::Degraded), "degraded");
  EXPECT_STREQ(fusionModeName(FusionMode::Conservative), "conservative");
}

TEST(FusionStatus, EntryAppendedOnce) {
  FusionStatus st;
  statusEntry(st, "lidar", SensorKind::Lidar).accepted = 3;
  EXPECT_EQ(statusEntry(st, "lidar", SensorKind::Lidar).accepted, 3);
  statusEntry(st, "stereo", SensorKind::Stereo);
  ASSERT_EQ(st.sensors.size(), 2u);
  EXPECT_EQ(st.sensors[1].sensor_id, "stereo");
  EXPECT_EQ(st.sensors[1].kind, SensorKind::Stereo);
}

TEST(FusionStatus, AlertsNameDegradedAndFailedSensorsAndConservativeMode) {
  FusionStatus st;
  EXPECT_EQ(statusAlerts(st), "");  // nothing known yet
  statusEntry(st, "imu", SensorKind::Imu);
  statusEntry(st, "lidar", SensorKind::Lidar);
  statusEntry(st, "stereo", SensorKind::Stereo);
  EXPECT_EQ(statusAlerts(st), "");  // all healthy, normal mode
  st.sensors[2].state = SensorState::Recovering;
  EXPECT_EQ(statusAlerts(st), "");  // back in the fusion
  st.sensors[1].state = SensorState::Failed;
  EXPECT_EQ(statusAlerts(st), "lidar failed");
  st.sensors[2].state = SensorState::Degraded;
  st.mode = FusionMode::Degraded;  // the mode follows from the states, which are named
  EXPECT_EQ(statusAlerts(st), "lidar failed; stereo degraded");
  st.mode = FusionMode::Conservative;
  EXPECT_EQ(statusAlerts(st), "lidar failed; stereo degraded; conservative propagation");
  for (auto& s : st.sensors) s.state = SensorState::Healthy;
  EXPECT_EQ(statusAlerts(st), "conservative propagation");
}
