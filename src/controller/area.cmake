# controller: outer-loop controller on the identified models (ROS-free library), its nodelet,
# tests; and the flight harness's metrics node. Paths relative to the package root.
add_library(uav_controller src/controller/closed_loop.cpp src/controller/gains_file.cpp
  src/controller/outer_loop_controller.cpp)
target_link_libraries(uav_controller uav_model yaml-cpp)

add_executable(bench_controller src/controller/bench_controller.cpp)
target_link_libraries(bench_controller uav_controller)
set_target_properties(bench_controller PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_controller test/controller/test_controller.cpp LIBS uav_controller)
  uav_add_gtest(test_gains_file test/controller/test_gains_file.cpp LIBS uav_controller)
endif()

add_library(uav_controller_nodelet src/controller/controller_nodelet.cpp src/controller/controller_ros.cpp)
target_link_libraries(uav_controller_nodelet uav_controller uav_common ${catkin_LIBRARIES})
add_dependencies(uav_controller_nodelet ${UAV_GENERATED_DEPS})

install(TARGETS uav_controller uav_controller_nodelet
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
        RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS bench_controller RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Flight harness: metrics.json + trajectory.png writer for launch/sim.launch.
catkin_install_python(PROGRAMS scripts/metrics_node.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  add_rostest_gtest(test_controller_nodelet test/controller/controller_nodelet.test
                    test/controller/test_controller_nodelet.cpp)
  target_link_libraries(test_controller_nodelet ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_controller_nodelet ${UAV_GENERATED_DEPS} uav_controller_nodelet)
  # Need the simulator (launch/simulator.launch, worlds/hall.yaml).
  add_rostest(test/controller/controller_rate.test)
  add_rostest(test/controller/hover_truth.test)
  add_rostest(test/controller/metrics_definitions.test DEPENDENCIES flight_events_score)
endif()
