<!-- The fusion nodelet in an existing manager.
     estimator: sliding_window (the adaptive method; static_fusion:=true switches every
     adaptive mechanism off for the static baseline) or dead_reckoning (the baselines of
     dead_reckoning_source). The adaptive parameters are dynamic_reconfigure parameters
     (cfg/Fusion.cfg) of this node: `rosrun dynamic_reconfigure dynparam set /fusion alpha 2`. -->
<launch>
  <arg name="manager" default="dfs_manager"/>
  <arg name="odom" default="true"/>
  <arg name="estimator" default="sliding_window"/>
  <arg name="static_fusion" default="false"/>
  <arg name="dead_reckoning_source" default="imu_odometry"/>
  <!-- the relative sensor the dead-reckoning baselines compose (the wheels, not a camera) -->
  <arg name="dead_reckoning_sensor" default="wheel_odom"/>
  <!-- IMU noise model of the preintegration (defaults: the simulator's consumer MEMS IMU) -->
  <arg name="imu_gyro_noise_density" default="0.005"/>
  <arg name="imu_accel_noise_density" default="0.05"/>
  <arg name="imu_gyro_random_walk" default="1.0e-5"/>
  <arg name="imu_accel_random_walk" default="1.0e-3"/>
  <arg name="trajectory_file" default="/tmp/dynamic_fusion_slam_trajectory.tum"/>
  <node pkg="nodelet" type="nodelet" name="fusion" args="load dynamic_fusion_slam/FusionNodelet $(arg manager)"
        output="screen">
    <param name="estimator" value="$(arg estimator)"/>
    <param name="dead_reckoning_source" value="$(arg dead_reckoning_source)"/>
    <param name="dead_reckoning_sensor" value="$(arg dead_reckoning_sensor)"/>
    <param name="imu_gyro_noise_density" value="$(arg imu_gyro_noise_density)"/>
    <param name="imu_accel_noise_density" value="$(arg imu_accel_noise_density)"/>
    <param name="imu_gyro_random_walk" value="$(arg imu_gyro_random_walk)"/>
    <param name="imu_accel_random_walk" value="$(arg imu_accel_random_walk)"/>
    <param name="use_odom_in" value="$(arg odom)"/>
    <param name="trajectory_file" value="$(arg trajectory_file)"/>
    <param name="map_frame" value="map"/>
    <param name="odom_frame" value="odom"/>
    <param name="base_frame" value="base_link"/>
    <rosparam if="$(arg static_fusion)">
      enable_adaptive_weights: false
      enable_innovation_gate: false
      adapt_gamma: false
      enable_robust_loss: false
      enable_unscented: false
      enable_mutual_information: false
      enable_complexity: false
      enable_health: false
      enable_fault_tolerance: false
    </rosparam>
  </node>
</launch>
