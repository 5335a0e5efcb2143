<library path="lib/libdynamic_fusion_slam_ros">
  <class name="dynamic_fusion_slam/FusionNodelet" type="dynamic_fusion_slam::FusionNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Fuses IMU, front-end measurements and odometry into odometry, path and TF.</description>
  </class>
  <class name="dynamic_fusion_slam/InputMonitorNodelet" type="dynamic_fusion_slam::InputMonitorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Checks every input topic (rate, type, frame, stamps) and reports it on /diagnostics.</description>
  </class>
  <class name="dynamic_fusion_slam/VisualFrontendNodelet" type="dynamic_fusion_slam::VisualFrontendNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Stereo or RGB-D visual odometry: relative motion with covariance and image-quality figures on `measurements`.</description>
  </class>
  <class name="dynamic_fusion_slam/LidarFrontendNodelet" type="dynamic_fusion_slam::LidarFrontendNodelet"
         base_class_type="nodelet::Nodelet">
    <description>3D LiDAR odometry (deskew, edge/plane features, scan-to-local-map registration): relative motion with covariance and degeneracy figures on `measurements`.</description>
  </class>
  <class name="dynamic_fusion_slam/MapNodelet" type="dynamic_fusion_slam::MapNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Maps from the fused poses: OctoMap 3D occupancy (markers, voxel cloud, .bt/.ot), MRPT point map and 2D occupancy grid; service save_map.</description>
  </class>
</library>
