# Fails the configuration when a file of the ROS-free core includes a ROS header.
# The same scan runs as the unit test `core_is_ros_free` so that a violation added after
# configuration still turns the test suite red.
set(DFS_ROS_HEADER_REGEX
  "#[ \t]*include[ \t]*[<\"](ros/|nodelet/|pluginlib/|tf2_ros/|tf/|rosbag/|cv_bridge/|image_transport/|pcl_conversions/|pcl_ros/|message_filters/|diagnostic_updater/|dynamic_reconfigure/|mrpt/ros1bridge/|[a-z_]+_msgs/)")

function(dfs_find_ros_includes out_var)
  set(offenders "")
  foreach(dir ${ARGN})
    file(GLOB_RECURSE files "${dir}/*.h" "${dir}/*.hpp" "${dir}/*.cpp")
    foreach(f ${files})
      file(STRINGS "${f}" hits REGEX "${DFS_ROS_HEADER_REGEX}")
      if(hits)
        list(APPEND offenders "${f}: ${hits}")
      endif()
    endforeach()
  endforeach()
  set(${out_var} "${offenders}" PARENT_SCOPE)
endfunction()

function(dfs_check_core_is_ros_free)
  dfs_find_ros_includes(offenders ${ARGN})
  if(offenders)
    string(REPLACE ";" "\n  " pretty "${offenders}")
    message(FATAL_ERROR "The ROS-free core includes ROS headers:\n  ${pretty}")
  endif()
endfunction()

# Script mode: cmake -DDIRS="a;b" -P CheckCoreIsRosFree.cmake
if(CMAKE_SCRIPT_MODE_FILE AND DIRS)
  dfs_check_core_is_ros_free(${DIRS})
  message(STATUS "core is ROS-free")
endif()
