<!-- The map nodelet in an existing manager: maps from the FUSED poses.
     Inputs: points_raw (sensor_msgs/PointCloud2), TF map <- sensor (the fusion's
     map->odom->base_link + /tf_static extrinsics) at each sweep's start and end;
     outputs (latched, slow, only while someone listens): map/octomap_markers (MarkerArray),
     map/octomap_cloud, map/points (PointCloud2), map/grid (nav_msgs/OccupancyGrid);
     service ~save_map (dynamic_fusion_slam/SaveMap: <prefix>.bt .ot _grid.png _points.txt). -->
<launch>
  <arg name="manager" default="dfs_manager"/>
  <arg name="map_frame" default="map"/>
  <arg name="sensor_frame" default=""/>            <!-- "": the cloud's frame_id -->
  <arg name="insert_every_n" default="5"/>         <!-- 10 Hz sweeps: 2 Hz insertion -->
  <arg name="publish_period" default="2.0"/>
  <arg name="save_prefix" default="/tmp/dfs_map"/>
  <arg name="octomap_resolution" default="0.15"/>
  <arg name="max_range" default="30.0"/>
  <!-- true: one OctoMap tree pass per sweep over its unique voxels (same map as octomap's
       insertPointCloud, 4-8x less CPU in bench_mapping); false: octomap's insertPointCloud -->
  <arg name="octomap_batch_insertion" default="true"/>
  <arg name="floor_z" default="0.0"/>              <!-- floor height in the map frame [m] -->
  <arg name="deskew" default="true"/>
  <node pkg="nodelet" type="nodelet" name="mapping"
        args="load dynamic_fusion_slam/MapNodelet $(arg manager)" output="screen">
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="sensor_frame" value="$(arg sensor_frame)"/>
    <param name="insert_every_n" value="$(arg insert_every_n)"/>
    <param name="publish_period" value="$(arg publish_period)"/>
    <param name="save_prefix" value="$(arg save_prefix)"/>
    <param name="deskew" value="$(arg deskew)"/>
    <param name="octomap/resolution" value="$(arg octomap_resolution)"/>
    <param name="octomap/max_range" value="$(arg max_range)"/>
    <param name="octomap/batch_insertion" value="$(arg octomap_batch_insertion)"/>
    <param name="points/max_range" value="$(arg max_range)"/>
    <param name="grid/floor_z" value="$(arg floor_z)"/>
  </node>
</launch>
