# Test targets, found by name so that adding a test file needs no edit here:
#   test/unit/core/test_*.cpp  gtest linked against the ROS-free core only (no roscore)
#   test/unit/ros/test_*.cpp   gtest linked against the ROS layer (no roscore)
#   test/rostest/*.test        rostests; test/rostest/*_tester.cpp are their test nodes
#   test/benchmarks/bench_*.cpp benchmarks: built, not run by ctest (scripts/benchmark.sh)
find_package(rostest REQUIRED)
find_package(roslaunch REQUIRED)
# Every launch file must parse and name packages and nodes that exist.
roslaunch_add_file_check(launch USE_TEST_DEPENDENCIES)

# Where the real recorded data lives (tests skip with a message when it is absent).
set(DFS_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "real sensor data")
set(DFS_TEST_DEFINITIONS DFS_DEFAULT_DATA_DIR="${DFS_DATA_DIR}"
                         DFS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_test(NAME core_is_ros_free COMMAND ${CMAKE_COMMAND}
  "-DDIRS=${PROJECT_SOURCE_DIR}/include/${PROJECT_NAME}/core;${PROJECT_SOURCE_DIR}/src/core"
  -P ${PROJECT_SOURCE_DIR}/cmake/CheckCoreIsRosFree.cmake)

file(GLOB DFS_CORE_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/unit/core/test_*.cpp)
foreach(src ${DFS_CORE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/unit)
  target_compile_definitions(${name} PRIVATE ${DFS_TEST_DEFINITIONS})
  target_compile_options(${name} PRIVATE ${DFS_WARNINGS})
  target_link_libraries(${name} ${PROJECT_NAME}_core gtest_main)
endforeach()

file(GLOB DFS_ROS_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/unit/ros/test_*.cpp)
foreach(src ${DFS_ROS_TESTS})
  get_filename_component(name ${src} NAME_WE)
  catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/unit)
  target_compile_definitions(${name} PRIVATE ${DFS_TEST_DEFINITIONS})
  target_compile_options(${name} PRIVATE ${DFS_WARNINGS})
  target_link_libraries(${name} ${PROJECT_NAME}_ros gtest_main)
endforeach()

file(GLOB DFS_TESTERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/rostest/*_tester.cpp)
set(DFS_TESTER_TARGETS "")
foreach(src ${DFS_TESTERS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} EXCLUDE_FROM_ALL ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/unit ${GTEST_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE ${DFS_TEST_DEFINITIONS})
  target_compile_options(${name} PRIVATE ${DFS_WARNINGS})
  target_link_libraries(${name} ${PROJECT_NAME}_ros ${GTEST_LIBRARIES})
  add_dependencies(tests ${name})
  list(APPEND DFS_TESTER_TARGETS ${name})
endforeach()

# Every rostest gets the data folder and a scratch folder for bags made at test time as args.
set(DFS_TEST_SCRATCH "${CMAKE_BINARY_DIR}/dfs_test_scratch")
file(MAKE_DIRECTORY ${DFS_TEST_SCRATCH})
# Short simulated bags the rostests play, made when the tests are built.
set(DFS_TEST_BAGS "")
if(TARGET simulate)
  set(bag ${DFS_TEST_SCRATCH}/indoor_hall_short.bag)
  add_custom_command(OUTPUT ${bag}
    COMMAND simulate --scenario ${PROJECT_SOURCE_DIR}/scenarios/indoor_hall.yaml --out ${bag}
            --duration 6
    DEPENDS simulate ${PROJECT_SOURCE_DIR}/scenarios/indoor_hall.yaml
    COMMENT "simulating the rostests' bag")
  list(APPEND DFS_TEST_BAGS ${bag})
  # RGB-D camera only (+ IMU, wheels): the visual front-end's RGB-D rostest.
  set(bag ${DFS_TEST_SCRATCH}/indoor_hall_rgbd_short.bag)
  add_custom_command(OUTPUT ${bag}
    COMMAND simulate --scenario ${PROJECT_SOURCE_DIR}/scenarios/indoor_hall.yaml --out ${bag}
            --duration 5 --rgbd --no-lidar
    DEPENDS simulate ${PROJECT_SOURCE_DIR}/scenarios/indoor_hall.yaml
    COMMENT "simulating the RGB-D rostest bag")
  list(APPEND DFS_TEST_BAGS ${bag})
endif()
add_custom_target(${PROJECT_NAME}_test_bags DEPENDS ${DFS_TEST_BAGS})
add_dependencies(tests ${PROJECT_NAME}_test_bags)

file(GLOB DFS_ROSTESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/rostest/*.test)
foreach(t ${DFS_ROSTESTS})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${t})
  add_rostest(${rel} ARGS data_dir:=${DFS_DATA_DIR} scratch_dir:=${DFS_TEST_SCRATCH}
              DEPENDENCIES ${DFS_TESTER_TARGETS} ${DFS_TOOLS})
endforeach()

file(GLOB DFS_BENCHMARKS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/benchmarks/bench_*.cpp)
foreach(src ${DFS_BENCHMARKS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} EXCLUDE_FROM_ALL ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/unit)
  target_compile_definitions(${name} PRIVATE ${DFS_TEST_DEFINITIONS})
  target_compile_options(${name} PRIVATE ${DFS_WARNINGS})
  target_link_libraries(${name} ${PROJECT_NAME}_ros)
  add_dependencies(tests ${name})
endforeach()
