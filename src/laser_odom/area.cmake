# laser_odom: laser scan-matching odometry (point-to-line ICP against keyframes, covariance from
# the match Hessian, IMU de-skew). ROS-free library, synthetic scans, nodelet, CARMEN-log tool.
add_library(uav_laser_odom src/laser_odom/carmen_log.cpp src/laser_odom/mirror_height.cpp src/laser_odom/scan_matcher.cpp)
add_library(uav_laser_odom_synthetic src/laser_odom/synthetic_scans.cpp)
target_link_libraries(uav_laser_odom_synthetic uav_laser_odom)

add_executable(bench_laser_odom src/laser_odom/bench_laser_odom.cpp)
target_link_libraries(bench_laser_odom uav_laser_odom_synthetic uav_laser_odom)

# Runs the scan matcher alone on a CARMEN log (FLASER lines) and writes a TUM trajectory.
add_executable(carmen_laser_odom src/laser_odom/carmen_laser_odom.cpp)
target_link_libraries(carmen_laser_odom uav_laser_odom)
# Writes a small CARMEN log of a synthetic flight through a furnished room (its test input).
add_executable(make_carmen_log src/laser_odom/make_carmen_log.cpp)
target_link_libraries(make_carmen_log uav_laser_odom_synthetic uav_laser_odom)
# Runs the scan matcher alone on a recorded flight bag and scores its heading against the truth.
add_executable(bag_laser_odom src/laser_odom/bag_laser_odom.cpp)
target_link_libraries(bag_laser_odom uav_laser_odom ${catkin_LIBRARIES})

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_laser_odom_matcher test/laser_odom/test_scan_matcher.cpp
    LIBS uav_laser_odom_synthetic uav_laser_odom)
  uav_add_gtest(test_mirror_height test/laser_odom/test_mirror_height.cpp
    LIBS uav_laser_odom uav_sim_sensors)
  uav_add_gtest(test_laser_odom_carmen test/laser_odom/test_carmen_log.cpp
    LIBS uav_laser_odom_synthetic uav_laser_odom)
  uav_add_gtest(test_bag_laser_odom test/laser_odom/test_bag_laser_odom.cpp
    LIBS uav_laser_odom_synthetic uav_laser_odom ${catkin_LIBRARIES})
endif()

add_library(uav_laser_odom_nodelet src/laser_odom/laser_odom_nodelet.cpp src/laser_odom/laser_odom_ros.cpp
  src/laser_odom/mirror_height_nodelet.cpp)
add_dependencies(uav_laser_odom_nodelet ${UAV_GENERATED_DEPS})
target_link_libraries(uav_laser_odom_nodelet uav_laser_odom ${catkin_LIBRARIES})

install(TARGETS uav_laser_odom uav_laser_odom_nodelet uav_laser_odom_synthetic
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS bag_laser_odom bench_laser_odom carmen_laser_odom make_carmen_log RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING AND TARGET test_laser_odom_carmen)
  target_compile_definitions(test_laser_odom_carmen PRIVATE
    UAV_CARMEN_TOOL="$<TARGET_FILE:carmen_laser_odom>" UAV_MAKE_CARMEN_LOG="$<TARGET_FILE:make_carmen_log>")
  add_dependencies(test_laser_odom_carmen carmen_laser_odom make_carmen_log)
endif()
if(CATKIN_ENABLE_TESTING AND TARGET test_bag_laser_odom)
  target_compile_definitions(test_bag_laser_odom PRIVATE UAV_BAG_TOOL="$<TARGET_FILE:bag_laser_odom>")
  add_dependencies(test_bag_laser_odom bag_laser_odom)
endif()

if(CATKIN_ENABLE_TESTING)
  add_rostest(test/laser_odom/mirror_height.test)  # the height mirror's nodelet, synthetic scans
  add_rostest(test/laser_odom/laser_odom_floor.test)  # the laser odometry's nodelet: the floor of a tilted scan
  # ... refuses a parameter out of range with a line that names it
  add_rostest_gtest(test_laser_odom_bad_param test/laser_odom/laser_odom_bad_param.test
                    test/laser_odom/test_laser_odom_bad_param.cpp)
  target_link_libraries(test_laser_odom_bad_param ${catkin_LIBRARIES})
  add_dependencies(test_laser_odom_bad_param uav_laser_odom_nodelet)
endif()
