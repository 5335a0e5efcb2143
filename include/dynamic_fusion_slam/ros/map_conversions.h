/**
 * @file map_conversions.h
 * @brief The mapping core's outputs as ROS messages (there is no octomap_msgs in Debian):
 * occupied voxels as a visualization_msgs/MarkerArray of CUBE_LISTs coloured by height and
 * as a sensor_msgs/PointCloud2 of voxel centres, point maps as PointCloud2, the 2D grid as
 * nav_msgs/OccupancyGrid.
 */
#pragma once

#include "dynamic_fusion_slam/core/mapping/occupancy_grid_2d.h"
#include "dynamic_fusion_slam/core/mapping/octomap_builder.h"

#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>

#include <vector>

namespace dynamic_fusion_slam {
namespace conversions {

/// Colour of height @p z over [z_min, z_max] (blue low .. red high; clamped), alpha 1.
std_msgs::ColorRGBA heightColor(double z, double z_min, double z_max);

/**
 * Occupied voxels as markers: a DELETEALL marker first (clears the previous map in rviz), then
 * one CUBE_LIST per distinct voxel size (pruned leaves are larger), namespace "occupied", ids
 * 1.., every cube coloured by its centre's height over [z_min, z_max] (z_min >= z_max: the
 * voxels' own height range).
 */
visualization_msgs::MarkerArray toMarkerArray(const std::vector<core::mapping::OccupiedVoxel>& voxels,
                                              const std_msgs::Header& header, double z_min = 0.0,
                                              double z_max = 0.0);

/// Points as PointCloud2 (x y z FLOAT32, 12 bytes per point, dense, height 1).
void pointsToMsg(const std::vector<Eigen::Vector3f>& points, const std_msgs::Header& header,
                 sensor_msgs::PointCloud2* msg);
/// Occupied voxel centres as PointCloud2 (as pointsToMsg).
void voxelsToMsg(const std::vector<core::mapping::OccupiedVoxel>& voxels, const std_msgs::Header& header,
                 sensor_msgs::PointCloud2* msg);

/// The grid array as nav_msgs/OccupancyGrid (origin at the lower-left corner, identity
/// orientation, z = @p z); map_load_time = header.stamp.
void gridToMsg(const core::mapping::OccupancyArray& grid, const std_msgs::Header& header,
               nav_msgs::OccupancyGrid* msg, double z = 0.0);

}  // namespace conversions
}  // namespace dynamic_fusion_slam
