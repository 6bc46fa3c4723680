# common: frame conventions and wall-clock log throttles (header-only) and the zero-copy ledger (shared by all nodelets
# of one manager process, so it must be a SHARED library). ROS-free.
add_library(uav_common SHARED src/common/zero_copy_ledger.cpp)
install(TARGETS uav_common
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
# Rate checks in sim time from header stamps (the rostests of several areas use it).
catkin_install_python(PROGRAMS test/common/stamp_rate_checker.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_frames test/common/test_frames.cpp)
  uav_add_gtest(test_log_throttle test/common/test_log_throttle.cpp)
  uav_add_gtest(test_zero_copy_ledger test/common/test_zero_copy_ledger.cpp LIBS uav_common pthread)
  # The C++ contact and loop rules (common/flight_events.h) on a series, for the comparison with
  # metrics_node.py's in test/controller/test_metrics_definitions.py.
  add_executable(flight_events_score test/common/flight_events_score.cpp)
  target_link_libraries(flight_events_score yaml-cpp)
  install(TARGETS flight_events_score RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  add_rostest(test/common/flight_rows.test)  # the bench's flight summary (scripts/flight_rows.py)
endif()
