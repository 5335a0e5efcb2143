cmake_minimum_required(VERSION 3.16)
project(dynamic_fusion_slam)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(DFS_WARNINGS -Wall -Wextra -Werror)

set(DFS_CATKIN_COMPONENTS
  roscpp nodelet pluginlib std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs
  visualization_msgs diagnostic_msgs diagnostic_updater dynamic_reconfigure tf2 tf2_ros
  tf2_eigen message_filters cv_bridge image_transport pcl_conversions rosbag message_generation)
find_package(catkin REQUIRED COMPONENTS ${DFS_CATKIN_COMPONENTS})

find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(octomap REQUIRED)
find_package(PCL REQUIRED COMPONENTS common io kdtree search filters features registration)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d video)
find_package(mrpt-maps REQUIRED)
find_package(mrpt-ros1bridge REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)

# --- the core must stay ROS-free: fail the configuration if a core file includes ROS ----
include(cmake/CheckCoreIsRosFree.cmake)
dfs_check_core_is_ros_free("${PROJECT_SOURCE_DIR}/include/${PROJECT_NAME}/core"
                           "${PROJECT_SOURCE_DIR}/src/core")

add_message_files(DIRECTORY msg FILES
  SensorQuality.msg SensorMeasurement.msg SensorWeight.msg SensorWeights.msg
  SensorHealthStatus.msg SensorHealth.msg)
add_service_files(DIRECTORY srv FILES SaveMap.srv SaveTrajectory.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

generate_dynamic_reconfigure_options(cfg/Fusion.cfg cfg/Visual.cfg cfg/Lidar.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_ros
  CATKIN_DEPENDS roscpp nodelet pluginlib std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs
    visualization_msgs diagnostic_msgs diagnostic_updater dynamic_reconfigure tf2 tf2_ros
    tf2_eigen message_filters cv_bridge image_transport pcl_conversions rosbag message_runtime
  DEPENDS EIGEN3 OCTOMAP)

# --- ROS-free core: Eigen, Ceres, OctoMap, PCL, OpenCV, MRPT ------------------------------
file(GLOB_RECURSE DFS_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/*.cpp)
add_library(${PROJECT_NAME}_core ${DFS_CORE_SOURCES})
target_include_directories(${PROJECT_NAME}_core PUBLIC
  ${PROJECT_SOURCE_DIR}/include ${EIGEN3_INCLUDE_DIR} ${OCTOMAP_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS}
  ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(${PROJECT_NAME}_core PUBLIC ${PCL_DEFINITIONS})
target_compile_options(${PROJECT_NAME}_core PRIVATE ${DFS_WARNINGS})
target_link_libraries(${PROJECT_NAME}_core PUBLIC
  Ceres::ceres ${OCTOMAP_LIBRARIES} ${PCL_LIBRARIES} ${OpenCV_LIBS} mrpt::maps
  yaml-cpp Threads::Threads)

# --- ROS layer: conversions, parameters, diagnostics, nodelets ----------------------------
file(GLOB_RECURSE DFS_ROS_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/ros/*.cpp)
add_library(${PROJECT_NAME}_ros ${DFS_ROS_SOURCES})
target_include_directories(${PROJECT_NAME}_ros PUBLIC ${catkin_INCLUDE_DIRS})
target_compile_options(${PROJECT_NAME}_ros PRIVATE ${DFS_WARNINGS})
target_link_libraries(${PROJECT_NAME}_ros PUBLIC ${PROJECT_NAME}_core ${catkin_LIBRARIES}
  mrpt::ros1bridge)
add_dependencies(${PROJECT_NAME}_ros ${PROJECT_NAME}_generate_messages_cpp
  ${PROJECT_NAME}_gencfg)

# --- tools: one executable per src/tools/*.cpp ---------------------------------------------
file(GLOB DFS_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/tools/*.cpp)
set(DFS_TOOLS "")
foreach(src ${DFS_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${DFS_WARNINGS})
  target_link_libraries(${name} ${PROJECT_NAME}_ros)
  list(APPEND DFS_TOOLS ${name})
endforeach()

# --- install -------------------------------------------------------------------------------
install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_ros ${DFS_TOOLS}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch cfg rviz scenarios DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# --- tests ---------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  include(cmake/DfsTests.cmake)
endif()
