<!--
  The whole system in one nodelet manager (zero-copy between the nodelets).
    roslaunch dynamic_fusion_slam dynamic_fusion_slam.launch bag:=/path/to/run.bag rviz:=true
  Inputs (remap them to your robot's topics): imu/data, points_raw, stereo/left|right/image_raw
  and camera_info, rgbd/image|depth|camera_info, odom_in, front-end measurements on
  `measurements`. Outputs: odometry, path, TF map->odom->base_link, sensor_weights,
  sensor_health, /diagnostics; with mapping:=true (default when lidar is on) the
  map/* topics and the mapping/save_map service.
-->
<launch>
  <arg name="imu" default="true"/>
  <arg name="lidar" default="true"/>
  <arg name="stereo" default="true"/>
  <arg name="rgbd" default="false"/>
  <arg name="odom" default="true"/>
  <arg name="mapping" default="$(arg lidar)"/>  <!-- maps from the fused poses and the LiDAR -->
  <arg name="bag" default=""/>
  <arg name="use_sim_time" default="$(eval arg('bag') != '')"/>
  <arg name="bag_rate" default="1.0"/>
  <arg name="clock_hz" default="100"/>    <!-- rate of the bag clock (1000: 1 ms resolution) -->
  <arg name="rviz" default="false"/>
  <arg name="estimator" default="sliding_window"/>  <!-- or dead_reckoning -->
  <arg name="static_fusion" default="false"/>        <!-- every adaptive mechanism off -->
  <arg name="dead_reckoning_source" default="imu_odometry"/>
  <arg name="manager" default="dfs_manager"/>
  <!-- LiDAR spin direction for the deskew: real Velodynes spin clockwise (seen from above);
       the project's simulator counter-clockwise, so pass false for its bags. -->
  <arg name="lidar_clockwise" default="true"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <include file="$(dirname)/include/fusion.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="odom" value="$(arg odom)"/>
    <arg name="estimator" value="$(arg estimator)"/>
    <arg name="static_fusion" value="$(arg static_fusion)"/>
    <arg name="dead_reckoning_source" value="$(arg dead_reckoning_source)"/>
  </include>

  <include if="$(arg lidar)" file="$(dirname)/include/lidar.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="clockwise" value="$(arg lidar_clockwise)"/>
  </include>

  <include if="$(arg mapping)" file="$(dirname)/include/mapping.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>

  <include if="$(arg stereo)" file="$(dirname)/include/visual.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="mode" value="stereo"/>
  </include>
  <include if="$(arg rgbd)" file="$(dirname)/include/visual.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="mode" value="rgbd"/>
  </include>

  <node pkg="nodelet" type="nodelet" name="input_monitor"
        args="load dynamic_fusion_slam/InputMonitorNodelet $(arg manager)">
    <param name="imu" value="$(arg imu)"/>
    <param name="lidar" value="$(arg lidar)"/>
    <param name="stereo" value="$(arg stereo)"/>
    <param name="rgbd" value="$(arg rgbd)"/>
    <param name="odom" value="$(arg odom)"/>
  </node>

  <node if="$(eval arg('bag') != '')" pkg="rosbag" type="play" name="bag_play"
        args="--clock --hz $(arg clock_hz) --quiet -r $(arg bag_rate) $(arg bag)" required="false">
    <remap from="/points_raw" to="points_raw"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(dirname)/../rviz/dynamic_fusion_slam.rviz"/>
</launch>
