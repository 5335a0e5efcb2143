<?xml version="1.0"?>
<package format="3">
  <name>dynamic_fusion_slam</name>
  <version>0.1.0</version>
  <description>
    SLAM for changing environments: IMU, camera and 3D LiDAR fused in a Ceres sliding-window
    graph with online reliability weights, innovation gating, robust loss and fault-tolerant
    modes. ROS-free core, thin nodelets, a deterministic multi-sensor simulator with ground
    truth and fault injection, and trajectory evaluation.
  </description>
  <maintainer email="dev@dynamic-fusion-slam.invalid">dynamic_fusion_slam developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>message_filters</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>pcl_conversions</depend>
  <depend>rosbag</depend>
  <depend>eigen</depend>
  <depend>libceres-dev</depend>
  <depend>liboctomap-dev</depend>
  <depend>libpcl-all-dev</depend>
  <depend>libopencv-dev</depend>
  <depend>mrpt2</depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
