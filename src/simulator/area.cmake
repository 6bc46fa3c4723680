# simulator: targets of this area (ROS-free library, nodelet, tests); paths relative to the package root.
# World: map_server YAML + image, MRPT grid, clearance (ROS-free).
add_library(uav_world src/simulator/world.cpp)
target_link_libraries(uav_world mrpt::maps yaml-cpp ${OpenCV_LIBRARIES})

# Sensors: laser, camera (headless EGL), IMU/AHRS, barometer (ROS-free).
add_library(uav_sim_sensors src/simulator/realism.cpp src/simulator/sensors.cpp)
target_link_libraries(uav_sim_sensors uav_world uav_model uav_baro mrpt::maps mrpt::obs mrpt::opengl yaml-cpp ${OpenCV_LIBRARIES})

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_sim_world test/simulator/test_world.cpp LIBS uav_world)
  uav_add_gtest(test_sim_sensors test/simulator/test_sensors.cpp LIBS uav_sim_sensors)
endif()

# Core simulation (model + world + sensor schedule), ROS-free; shared by the nodelet and the bench.
add_library(uav_sim_core src/simulator/ground.cpp src/simulator/simulation.cpp)
target_link_libraries(uav_sim_core uav_sim_sensors uav_world uav_model)

# SimulatorNodelet (thin ROS shell).
add_library(uav_simulator_nodelet src/simulator/simulator_nodelet.cpp)
# (not UAV_GENERATED_DEPS: its _gencfg target exists only once some area has a cfg/*.cfg)
add_dependencies(uav_simulator_nodelet ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
target_link_libraries(uav_simulator_nodelet uav_sim_core uav_common ${catkin_LIBRARIES})

add_executable(bench_simulator src/simulator/bench_simulator.cpp)
target_link_libraries(bench_simulator uav_sim_core)
target_compile_definitions(bench_simulator PRIVATE UAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

install(TARGETS uav_sim_core uav_sim_sensors uav_simulator_nodelet uav_world
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS bench_simulator RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Scripted sensor faults (sim.launch faults:=<yaml>), ROS-free.
add_library(uav_sim_faults src/simulator/fault_injector.cpp)
target_link_libraries(uav_sim_faults yaml-cpp ${OpenCV_LIBRARIES})
target_link_libraries(uav_simulator_nodelet uav_sim_faults)
install(TARGETS uav_sim_faults ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION} RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_sim_faults test/simulator/test_fault_injector.cpp LIBS uav_sim_faults uav_sim_core)
  if(TARGET test_sim_faults)
    target_compile_definitions(test_sim_faults PRIVATE UAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  uav_add_gtest(test_sim_simulation test/simulator/test_simulation.cpp LIBS uav_sim_core)
  uav_add_gtest(test_sim_realism test/simulator/test_realism.cpp LIBS uav_sim_core)
  if(TARGET test_sim_realism)
    target_compile_definitions(test_sim_realism PRIVATE UAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  if(TARGET test_sim_simulation)
    target_compile_definitions(test_sim_simulation PRIVATE UAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  # In a real nodelet manager: rates in sim time (stamp_rate_checker.py), lockstep and input rejection.
  add_rostest(test/simulator/simulator_rates.test)
  add_rostest_gtest(test_sim_lockstep test/simulator/simulator_lockstep.test test/simulator/test_sim_lockstep.cpp)
  if(TARGET test_sim_lockstep)
    add_dependencies(test_sim_lockstep ${PROJECT_NAME}_generate_messages_cpp uav_simulator_nodelet)
    target_link_libraries(test_sim_lockstep ${catkin_LIBRARIES})
  endif()
  add_rostest_gtest(test_sim_bad_world test/simulator/simulator_bad_world.test test/simulator/test_sim_bad_world.cpp)
  if(TARGET test_sim_bad_world)
    add_dependencies(test_sim_bad_world uav_simulator_nodelet)
    target_link_libraries(test_sim_bad_world ${catkin_LIBRARIES})
  endif()
endif()
