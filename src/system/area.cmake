# system: the whole-flight plumbing — the in-manager bag recorder, sensor mountings for real vehicles, the zero-copy check,
# replay/onboard launch wiring and their rostests.
# The offboard camera stream (rate gate, downscale): ROS-free.
add_library(uav_system src/system/image_throttle.cpp)
target_link_libraries(uav_system ${OpenCV_LIBS})
add_library(uav_system_nodelet src/system/bag_recorder_nodelet.cpp src/system/image_throttle_nodelet.cpp
  src/system/image_throttle_ros.cpp src/system/mounts_nodelet.cpp src/system/zero_copy_check_nodelet.cpp)
add_dependencies(uav_system_nodelet ${UAV_GENERATED_DEPS})
target_link_libraries(uav_system_nodelet uav_system uav_common ${catkin_LIBRARIES} ${OpenCV_LIBS})
install(TARGETS uav_system uav_system_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
catkin_install_python(PROGRAMS test/system/zero_copy_checker.py test/system/replay_checker.py
  test/system/bag_recorder_checker.py test/system/fly_exit_code_checker.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/fly DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  add_rostest(test/system/fly_exit_code.test)
  add_rostest(test/system/bag_recorder.test)
  add_rostest(test/system/bag_recorder_sim_time.test)
  add_rostest(test/system/zero_copy.test)
  add_rostest(test/system/replay.test)
  add_rostest(test/system/flight_estimate.test)
  add_rostest(test/system/flight_estimate_laser.test)
  add_rostest(test/system/hover_push_estimate.test)
endif()
# network: the two-machine set-up across two network namespaces (test/network/netns_test.py, as
# root; skipped otherwise). A CMake test that writes its own JUnit file, skips included.
catkin_install_python(PROGRAMS test/network/network_monitor.py test/system/replay_mounts_checker.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  # A flight recorded with non-default mountings replays with them (replay.launch plays /tf_static).
  add_rostest(test/system/replay_mounts.test)
  uav_add_gtest(test_image_throttle test/network/test_image_throttle.cpp LIBS uav_system ${OpenCV_LIBS})
  catkin_run_tests_target("network" "netns" "network-netns.xml"
    COMMAND "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/network/netns_test.py --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/network-netns.xml --artifacts ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/network_netns")
endif()
