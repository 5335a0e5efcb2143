<!-- The LiDAR front-end nodelet in an existing manager.
     Inputs: points_raw (sensor_msgs/PointCloud2), imu/data (deskew), /tf_static (extrinsics);
     outputs: measurements (to the fusion, body frame), lidar/registered_scan and
     lidar/local_map (lazy, in odom_frame). Tunables: cfg/Lidar.cfg (dynamic_reconfigure). -->
<launch>
  <arg name="manager" default="dfs_manager"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="lidar_frame" default=""/>             <!-- "": the cloud's frame_id -->
  <arg name="odom_frame" default="lidar_odom"/>
  <arg name="sensor_id" default="lidar"/>
  <arg name="num_rings" default="16"/>
  <arg name="vertical_fov_min_deg" default="-15.0"/>
  <arg name="vertical_fov_max_deg" default="15.0"/>
  <arg name="clockwise" default="true"/>
  <arg name="use_imu" default="true"/>
  <arg name="expected_rate" default="10.0"/>
  <node pkg="nodelet" type="nodelet" name="lidar_frontend"
        args="load dynamic_fusion_slam/LidarFrontendNodelet $(arg manager)" output="screen">
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="lidar_frame" value="$(arg lidar_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="sensor_id" value="$(arg sensor_id)"/>
    <param name="num_rings" value="$(arg num_rings)"/>
    <param name="vertical_fov_min_deg" value="$(arg vertical_fov_min_deg)"/>
    <param name="vertical_fov_max_deg" value="$(arg vertical_fov_max_deg)"/>
    <param name="clockwise" value="$(arg clockwise)"/>
    <param name="use_imu" value="$(arg use_imu)"/>
    <param name="expected_rate" value="$(arg expected_rate)"/>
  </node>
</launch>
