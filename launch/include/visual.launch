<!-- The visual front-end nodelet in an existing manager (stereo or RGB-D).
     Inputs: stereo/left|right/image_raw + camera_info, or rgbd/image|depth|camera_info;
     output: measurements (to the fusion) and visual/debug_image (lazy). -->
<launch>
  <arg name="manager" default="dfs_manager"/>
  <arg name="mode" default="stereo"/>              <!-- stereo | rgbd -->
  <arg name="sync" default="exact"/>               <!-- exact | approximate -->
  <arg name="queue_size" default="10"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="sensor_id" default="$(arg mode)"/>
  <arg name="expected_rate" default="20.0"/>
  <node pkg="nodelet" type="nodelet" name="visual_$(arg mode)"
        args="load dynamic_fusion_slam/VisualFrontendNodelet $(arg manager)" output="screen">
    <param name="mode" value="$(arg mode)"/>
    <param name="sync" value="$(arg sync)"/>
    <param name="queue_size" value="$(arg queue_size)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="sensor_id" value="$(arg sensor_id)"/>
    <param name="expected_rate" value="$(arg expected_rate)"/>
  </node>
</launch>
