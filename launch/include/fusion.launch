<!-- The fusion nodelet in an existing manager. -->
<launch>
  <arg name="manager" default="dfs_manager"/>
  <arg name="odom" default="true"/>
  <arg name="estimator" default="dead_reckoning"/>
  <arg name="dead_reckoning_source" default="imu_odometry"/>
  <!-- the relative sensor the dead-reckoning baselines compose (the wheels, not a camera) -->
  <arg name="dead_reckoning_sensor" default="wheel_odom"/>
  <arg name="trajectory_file" default="/tmp/dynamic_fusion_slam_trajectory.tum"/>
  <node pkg="nodelet" type="nodelet" name="fusion" args="load dynamic_fusion_slam/FusionNodelet $(arg manager)"
        output="screen">
    <param name="estimator" value="$(arg estimator)"/>
    <param name="dead_reckoning_source" value="$(arg dead_reckoning_source)"/>
    <param name="dead_reckoning_sensor" value="$(arg dead_reckoning_sensor)"/>
    <param name="use_odom_in" value="$(arg odom)"/>
    <param name="trajectory_file" value="$(arg trajectory_file)"/>
    <param name="map_frame" value="map"/>
    <param name="odom_frame" value="odom"/>
    <param name="base_frame" value="base_link"/>
  </node>
</launch>
