// The map outputs as ROS messages: markers grouped by voxel size after a DELETEALL, coloured
// blue (low) .. red (high); voxel centres and points as PointCloud2 that read back; the grid
// array as nav_msgs/OccupancyGrid with the same cells, origin and resolution. And the map
// nodelet's parameters: defaults valid, bad ones reported.
#include "dynamic_fusion_slam/ros/map_conversions.h"
#include "dynamic_fusion_slam/ros/map_parameters.h"

#include <gtest/gtest.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>

using namespace dynamic_fusion_slam;
using core::mapping::OccupiedVoxel;

namespace {
std_msgs::Header header() {
  std_msgs::Header h;
  h.frame_id = "map";
  h.stamp = ros::Time(100, 5);
  return h;
}
}  // namespace

TEST(MapConversions, HeightColorEnds) {
  const auto lo = conversions::heightColor(0.0, 0.0, 2.0), hi = conversions::heightColor(2.0, 0.0, 2.0);
  EXPECT_FLOAT_EQ(lo.b, 1.f);
  EXPECT_FLOAT_EQ(lo.r, 0.f);
  EXPECT_FLOAT_EQ(hi.r, 1.f);
  EXPECT_FLOAT_EQ(hi.b, 0.f);
  const auto below = conversions::heightColor(-5.0, 0.0, 2.0);
  EXPECT_FLOAT_EQ(below.b, lo.b);  // clamped
  const auto nan = conversions::heightColor(std::nan(""), 0.0, 2.0);
  EXPECT_FLOAT_EQ(nan.a, 1.f);
  EXPECT_TRUE(std::isfinite(nan.r) && std::isfinite(nan.g) && std::isfinite(nan.b));
}

TEST(MapConversions, MarkersGroupedBySize) {
  const std::vector<OccupiedVoxel> v = {{Eigen::Vector3f(0, 0, 0), 0.1f, 0.9f},
                                        {Eigen::Vector3f(1, 0, 2), 0.1f, 0.8f},
                                        {Eigen::Vector3f(2, 0, 1), 0.2f, 0.7f}};
  const auto m = conversions::toMarkerArray(v, header());
  ASSERT_EQ(m.markers.size(), 3u);
  EXPECT_EQ(m.markers[0].action, visualization_msgs::Marker::DELETEALL);
  EXPECT_EQ(m.markers[1].type, visualization_msgs::Marker::CUBE_LIST);
  EXPECT_EQ(m.markers[1].header.frame_id, "map");
  EXPECT_NEAR(m.markers[1].scale.x, 0.1, 1e-6);
  ASSERT_EQ(m.markers[1].points.size(), 2u);
  ASSERT_EQ(m.markers[1].colors.size(), 2u);
  EXPECT_NEAR(m.markers[2].scale.x, 0.2, 1e-6);
  ASSERT_EQ(m.markers[2].points.size(), 1u);
  EXPECT_NE(m.markers[1].id, m.markers[2].id);
  // Auto range: z 0 .. 2, so the first voxel is blue and the second red.
  EXPECT_FLOAT_EQ(m.markers[1].colors[0].b, 1.f);
  EXPECT_FLOAT_EQ(m.markers[1].colors[1].r, 1.f);
  EXPECT_DOUBLE_EQ(m.markers[1].points[1].z, 2.0);
  // Empty map: only the DELETEALL.
  EXPECT_EQ(conversions::toMarkerArray({}, header()).markers.size(), 1u);
}

TEST(MapConversions, CloudsReadBack) {
  const std::vector<Eigen::Vector3f> pts = {{1, 2, 3}, {-4, 5.5f, 0}};
  sensor_msgs::PointCloud2 msg;
  conversions::pointsToMsg(pts, header(), &msg);
  EXPECT_EQ(msg.width, 2u);
  EXPECT_EQ(msg.height, 1u);
  EXPECT_EQ(msg.point_step, 12u);
  EXPECT_EQ(msg.header.frame_id, "map");
  sensor_msgs::PointCloud2ConstIterator<float> x(msg, "x"), y(msg, "y"), z(msg, "z");
  EXPECT_FLOAT_EQ(*x, 1.f);
  EXPECT_FLOAT_EQ(*z, 3.f);
  ++x, ++y, ++z;
  EXPECT_FLOAT_EQ(*y, 5.5f);
  sensor_msgs::PointCloud2 vox;
  conversions::voxelsToMsg({{Eigen::Vector3f(0.05f, 0.15f, 0.25f), 0.1f, 0.9f}}, header(), &vox);
  EXPECT_EQ(vox.width, 1u);
  sensor_msgs::PointCloud2ConstIterator<float> vz(vox, "z");
  EXPECT_FLOAT_EQ(*vz, 0.25f);
  conversions::pointsToMsg({}, header(), &msg);
  EXPECT_EQ(msg.width, 0u);
  EXPECT_TRUE(msg.data.empty());
}

TEST(MapConversions, GridMessage) {
  core::mapping::OccupancyArray a;
  a.width = 3;
  a.height = 2;
  a.resolution = 0.5;
  a.origin_x = -1.0;
  a.origin_y = 2.0;
  a.data = {-1, 0, 100, 50, -1, 7};
  nav_msgs::OccupancyGrid g;
  conversions::gridToMsg(a, header(), &g, 0.25);
  EXPECT_EQ(g.info.width, 3u);
  EXPECT_EQ(g.info.height, 2u);
  EXPECT_FLOAT_EQ(g.info.resolution, 0.5f);
  EXPECT_DOUBLE_EQ(g.info.origin.position.x, -1.0);
  EXPECT_DOUBLE_EQ(g.info.origin.position.y, 2.0);
  EXPECT_DOUBLE_EQ(g.info.origin.position.z, 0.25);
  EXPECT_DOUBLE_EQ(g.info.origin.orientation.w, 1.0);
  ASSERT_EQ(g.data.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(g.data[i], a.data[i]);
  EXPECT_EQ(g.info.map_load_time, header().stamp);
}

TEST(MapParameters, DefaultsValidBadOnesReported) {
  MapNodeletOptions o;
  EXPECT_EQ(o.validate(), "");
  o.map_frame = "/map";
  o.queue_size = 0;
  o.tf_wait = -1.0;
  o.publish_period = 0.0;
  o.color_z_min = 2.0;
  o.color_z_max = 1.0;
  o.save_prefix = "";
  o.mapper.insert_every_n = 0;
  o.mapper.grid.slice_min = 3.0;
  const std::string e = o.validate();
  for (const char* k : {"map_frame", "queue_size", "tf_wait", "publish_period", "color_z_min", "save_prefix",
                        "insert_every_n", "grid: "}) {
    EXPECT_NE(e.find(k), std::string::npos) << k << " not reported in: " << e;
  }
  MapNodeletOptions same;
  same.sensor_frame = "map";
  EXPECT_NE(same.validate().find("sensor_frame"), std::string::npos);
}
