# flight: the flight manager (arming, take-off, landing, failsafes): ROS-free state machine and
# health monitor, its nodelet, tests. Paths relative to the package root.
add_library(uav_flight src/flight/flight_state_machine.cpp src/flight/health_monitor.cpp)
target_link_libraries(uav_flight uav_controller uav_model)

add_library(uav_flight_nodelet src/flight/flight_manager_nodelet.cpp src/flight/flight_manager_ros.cpp)
target_link_libraries(uav_flight_nodelet uav_flight uav_controller_nodelet uav_common ${catkin_LIBRARIES})  # toVehicleState, toReferenceState
add_dependencies(uav_flight_nodelet ${UAV_GENERATED_DEPS})

install(TARGETS uav_flight uav_flight_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_flight_state_machine test/flight/test_flight_state_machine.cpp LIBS uav_flight)
endif()

if(CATKIN_ENABLE_TESTING)
  # Whole flights from the floor with one scripted fault each (sim.launch faults:=).
  add_rostest(test/flight/flight_manager_services.test)
  add_rostest(test/flight/fault_imu_gap.test)
  add_rostest(test/flight/fault_camera_black.test)
  add_rostest(test/flight/fault_laser_blocked.test)
  add_rostest(test/flight/fault_baro_stop.test)
  add_rostest(test/flight/fault_camera_frozen.test)
  add_rostest(test/flight/fault_baro_step.test)
  add_rostest(test/flight/fault_baro_step_flow_baro.test)
  add_rostest(test/flight/floor_wait.test)
  add_rostest(test/flight/fault_tolerated.test)
endif()
