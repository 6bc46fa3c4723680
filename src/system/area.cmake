# system: the whole-flight plumbing — the in-manager bag recorder, sensor mountings for real vehicles, the zero-copy check,
# replay/onboard launch wiring and their rostests.
add_library(uav_system_nodelet src/system/bag_recorder_nodelet.cpp src/system/mounts_nodelet.cpp src/system/zero_copy_check_nodelet.cpp)
add_dependencies(uav_system_nodelet ${UAV_GENERATED_DEPS})
target_link_libraries(uav_system_nodelet uav_common ${catkin_LIBRARIES})
install(TARGETS uav_system_nodelet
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
  add_rostest(test/system/hover_push_estimate.test)
endif()
