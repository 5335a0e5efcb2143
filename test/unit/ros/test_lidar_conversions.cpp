// PointCloud2 <-> LidarSweep: round trip of every field, field detection with and without
// ring / time / intensity, other drivers' time conventions, wrong field types, empty clouds,
// non-dense clouds with NaN, malformed data (no roscore needed).
#include "dynamic_fusion_slam/ros/lidar_conversions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

using namespace dynamic_fusion_slam;
using sensor_msgs::PointField;
namespace l = dynamic_fusion_slam::core::lidar;

namespace {

l::LidarSweep makeSweep(int n) {
  l::LidarSweep s;
  s.stamp = 1000.25;
  s.has_ring = s.has_time = true;
  for (int i = 0; i < n; ++i) {
    l::LidarPoint p;
    p.x = 1.0f + 0.5f * i;
    p.y = -2.0f + 0.25f * i;
    p.z = 0.125f * i;
    p.intensity = 10.0f * i;
    p.ring = static_cast<std::uint16_t>(i % 16);
    p.time = 0.001f * i;
    s.points.push_back(p);
  }
  return s;
}

PointField field(const std::string& name, std::uint32_t offset, std::uint8_t type) {
  PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

/// A cloud with the given fields, one point per value row (all fields written as their type).
sensor_msgs::PointCloud2 custom(const std::vector<PointField>& fields, std::uint32_t step, int n) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp.fromSec(50.0);
  m.header.frame_id = "lidar_link";
  m.height = 1;
  m.width = static_cast<std::uint32_t>(n);
  m.fields = fields;
  m.point_step = step;
  m.row_step = step * m.width;
  m.data.assign(m.row_step, 0);
  return m;
}

template <typename T>
void put(sensor_msgs::PointCloud2& m, int i, std::uint32_t offset, T v) {
  std::memcpy(m.data.data() + i * m.point_step + offset, &v, sizeof(T));
}

TEST(LidarConversions, RoundTripKeepsEveryField) {
  const l::LidarSweep s = makeSweep(40);
  const sensor_msgs::PointCloud2 msg = conversions::sweepToMsg(s, "lidar_link");
  EXPECT_EQ(msg.header.frame_id, "lidar_link");
  EXPECT_EQ(msg.width, 40u);
  EXPECT_TRUE(msg.is_dense);
  l::LidarSweep back;
  conversions::CloudFields f;
  ASSERT_EQ(conversions::sweepFromMsg(msg, &back, &f), "");
  EXPECT_TRUE(f.intensity && f.ring && f.time);
  EXPECT_EQ(f.time_field, "time");
  EXPECT_EQ(f.points, 40u);
  EXPECT_EQ(f.non_finite, 0u);
  EXPECT_NEAR(back.stamp, s.stamp, 1e-6);
  ASSERT_EQ(back.points.size(), s.points.size());
  EXPECT_TRUE(back.has_ring && back.has_time);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    EXPECT_FLOAT_EQ(back.points[i].x, s.points[i].x);
    EXPECT_FLOAT_EQ(back.points[i].y, s.points[i].y);
    EXPECT_FLOAT_EQ(back.points[i].z, s.points[i].z);
    EXPECT_FLOAT_EQ(back.points[i].intensity, s.points[i].intensity);
    EXPECT_EQ(back.points[i].ring, s.points[i].ring);
    EXPECT_FLOAT_EQ(back.points[i].time, s.points[i].time);
  }
}

TEST(LidarConversions, WithoutRingAndTimeTheSweepSaysSo) {
  l::LidarSweep s = makeSweep(5);
  s.has_ring = s.has_time = false;
  const auto msg = conversions::sweepToMsg(s, "lidar_link");
  EXPECT_EQ(msg.fields.size(), 4u);
  l::LidarSweep back;
  conversions::CloudFields f;
  ASSERT_EQ(conversions::sweepFromMsg(msg, &back, &f), "");
  EXPECT_TRUE(f.intensity);
  EXPECT_FALSE(f.ring || f.time || back.has_ring || back.has_time);
  EXPECT_EQ(back.points.size(), 5u);
}

TEST(LidarConversions, XyzOnlyCloudAndFloat64Coordinates) {
  auto m = custom({field("x", 0, PointField::FLOAT64), field("y", 8, PointField::FLOAT64),
                   field("z", 16, PointField::FLOAT64)}, 24, 2);
  put(m, 0, 0, 1.5);
  put(m, 0, 8, -2.5);
  put(m, 0, 16, 0.75);
  put(m, 1, 0, 3.0);
  l::LidarSweep s;
  conversions::CloudFields f;
  ASSERT_EQ(conversions::sweepFromMsg(m, &s, &f), "");
  EXPECT_FALSE(f.intensity || f.ring || f.time);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_FLOAT_EQ(s.points[0].x, 1.5f);
  EXPECT_FLOAT_EQ(s.points[0].y, -2.5f);
  EXPECT_FLOAT_EQ(s.points[0].z, 0.75f);
  EXPECT_FLOAT_EQ(s.points[0].intensity, 0.0f);
  EXPECT_FLOAT_EQ(s.points[1].x, 3.0f);
}

TEST(LidarConversions, OusterNanosecondsAndHesaiAbsoluteTimes) {
  // Ouster: t UINT32 ns after the stamp, reflectivity UINT16, ring UINT8.
  auto m = custom({field("x", 0, PointField::FLOAT32), field("y", 4, PointField::FLOAT32),
                   field("z", 8, PointField::FLOAT32), field("t", 12, PointField::UINT32),
                   field("reflectivity", 16, PointField::UINT16), field("ring", 18, PointField::UINT8)},
                  20, 1);
  put(m, 0, 0, 1.0f);
  put(m, 0, 12, std::uint32_t(25000000));  // 25 ms
  put(m, 0, 16, std::uint16_t(300));
  put(m, 0, 18, std::uint8_t(7));
  l::LidarSweep s;
  conversions::CloudFields f;
  ASSERT_EQ(conversions::sweepFromMsg(m, &s, &f), "");
  EXPECT_EQ(f.time_field, "t");
  EXPECT_NEAR(s.points[0].time, 0.025, 1e-7);
  EXPECT_FLOAT_EQ(s.points[0].intensity, 300.0f);
  EXPECT_EQ(s.points[0].ring, 7);
  // Hesai: timestamp FLOAT64 absolute seconds.
  auto h = custom({field("x", 0, PointField::FLOAT32), field("y", 4, PointField::FLOAT32),
                   field("z", 8, PointField::FLOAT32), field("timestamp", 16, PointField::FLOAT64)},
                  24, 1);
  put(h, 0, 16, 50.0625);
  ASSERT_EQ(conversions::sweepFromMsg(h, &s, &f), "");
  EXPECT_TRUE(s.has_time);
  EXPECT_NEAR(s.points[0].time, 0.0625, 1e-6);
}

TEST(LidarConversions, WrongFieldTypes) {
  // Integer coordinates: refused with the field_type key.
  auto m = custom({field("x", 0, PointField::INT32), field("y", 4, PointField::FLOAT32),
                   field("z", 8, PointField::FLOAT32)}, 12, 1);
  l::LidarSweep s;
  EXPECT_EQ(conversions::sweepFromMsg(m, &s).rfind("field_type:", 0), 0u);
  // Float ring and int8 time: ignored (the core recovers them), named in the note.
  auto r = custom({field("x", 0, PointField::FLOAT32), field("y", 4, PointField::FLOAT32),
                   field("z", 8, PointField::FLOAT32), field("ring", 12, PointField::FLOAT32),
                   field("time", 16, PointField::INT8)}, 20, 1);
  conversions::CloudFields f;
  ASSERT_EQ(conversions::sweepFromMsg(r, &s, &f), "");
  EXPECT_FALSE(s.has_ring || s.has_time);
  EXPECT_NE(f.note.find("ring"), std::string::npos);
  EXPECT_NE(f.note.find("time"), std::string::npos);
  // No z at all.
  auto nz = custom({field("x", 0, PointField::FLOAT32), field("y", 4, PointField::FLOAT32)}, 8, 1);
  EXPECT_EQ(conversions::sweepFromMsg(nz, &s).rfind("missing_fields:", 0), 0u);
  // A field beyond point_step.
  auto out = custom({field("x", 0, PointField::FLOAT32), field("y", 4, PointField::FLOAT32),
                     field("z", 10, PointField::FLOAT32)}, 12, 1);
  EXPECT_EQ(conversions::sweepFromMsg(out, &s).rfind("malformed:", 0), 0u);
}

TEST(LidarConversions, EmptyMalformedAndBigEndian) {
  l::LidarSweep s = makeSweep(3);
  auto empty = conversions::sweepToMsg(l::LidarSweep(), "lidar_link");
  conversions::CloudFields f;
  EXPECT_EQ(conversions::sweepFromMsg(empty, &s, &f), "");
  EXPECT_TRUE(s.points.empty());
  EXPECT_EQ(f.points, 0u);
  auto short_data = conversions::sweepToMsg(makeSweep(10), "lidar_link");
  short_data.data.resize(short_data.data.size() - 1);
  EXPECT_EQ(conversions::sweepFromMsg(short_data, &s).rfind("malformed:", 0), 0u);
  auto be = conversions::sweepToMsg(makeSweep(2), "lidar_link");
  be.is_bigendian = true;
  EXPECT_EQ(conversions::sweepFromMsg(be, &s).rfind("malformed:", 0), 0u);
}

TEST(LidarConversions, NonDenseCloudWithNanIsConvertedAndCounted) {
  l::LidarSweep s = makeSweep(6);
  s.points[1].x = std::numeric_limits<float>::quiet_NaN();
  s.points[4].z = std::numeric_limits<float>::infinity();
  const auto msg = conversions::sweepToMsg(s, "lidar_link");
  EXPECT_FALSE(msg.is_dense);
  l::LidarSweep back;
  conversions::CloudFields f;
  ASSERT_EQ(conversions::sweepFromMsg(msg, &back, &f), "");
  EXPECT_EQ(back.points.size(), 6u);  // kept: the core's preprocessing drops and counts them
  EXPECT_EQ(f.non_finite, 2u);
  EXPECT_TRUE(std::isnan(back.points[1].x));
  // An organised (height > 1) cloud with row padding.
  auto org = custom({field("x", 0, PointField::FLOAT32), field("y", 4, PointField::FLOAT32),
                     field("z", 8, PointField::FLOAT32)}, 12, 2);
  org.height = 2;
  org.row_step = 28;  // 4 bytes of padding per row
  org.data.assign(56, 0);
  float v = 9.0f;
  std::memcpy(org.data.data() + 28 + 12, &v, 4);  // row 1, column 1, x
  ASSERT_EQ(conversions::sweepFromMsg(org, &back, &f), "");
  ASSERT_EQ(back.points.size(), 4u);
  EXPECT_FLOAT_EQ(back.points[3].x, 9.0f);
}

TEST(LidarConversions, PclCloudForRviz) {
  l::Cloud c;
  l::PointT p;
  p.x = 1;
  p.y = 2;
  p.z = 3;
  p.intensity = 4;
  c.push_back(p);
  sensor_msgs::PointCloud2 m;
  conversions::cloudToMsg(c, &m);
  EXPECT_EQ(m.width, 1u);
  EXPECT_EQ(m.point_step, 16u);
  l::LidarSweep back;
  ASSERT_EQ(conversions::sweepFromMsg(m, &back), "");
  EXPECT_FLOAT_EQ(back.points[0].z, 3.0f);
  EXPECT_FLOAT_EQ(back.points[0].intensity, 4.0f);
}

}  // namespace
