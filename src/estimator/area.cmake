# estimator: targets of this area (ROS-free library, nodelet, tests); paths relative to the package root.
# ROS-free core: barometer height (eq. 13), the paper's KF (eq. 14) and the bias variant, the
# 50 Hz estimator with delayed-measurement handling.
# The barometer height of eq. 13 alone: the simulator's barometer uses it too (one implementation).
add_library(uav_baro src/estimator/baro_height.cpp)
add_library(uav_estimator src/estimator/kalman_filter.cpp src/estimator/state_estimator.cpp)
target_link_libraries(uav_estimator uav_baro)
# Synthetic logs from the identified model (Q/R identification, accuracy tests, bench, bags).
add_library(uav_estimator_synth src/estimator/synthetic_flight.cpp)
target_link_libraries(uav_estimator_synth uav_estimator uav_model)
install(TARGETS uav_estimator_synth
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})

add_executable(bench_estimator src/estimator/bench_estimator.cpp)
install(TARGETS bench_estimator RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
target_link_libraries(bench_estimator uav_estimator_synth uav_estimator)

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_estimator_filter test/estimator/test_kalman_filter.cpp LIBS uav_estimator)
  uav_add_gtest(test_estimator_core test/estimator/test_state_estimator.cpp LIBS uav_estimator)
  uav_add_gtest(test_estimator_accuracy test/estimator/test_accuracy.cpp LIBS uav_estimator_synth uav_estimator)
  # Laser odometry fusion and its fallbacks (laser cut, walls out of range, degenerate axis).
  uav_add_gtest(test_estimator_laser test/estimator/test_laser_fusion.cpp LIBS uav_estimator_synth uav_estimator)
endif()

# EstimatorNodelet: thin ROS layer over uav_estimator.
add_library(uav_estimator_nodelet src/estimator/estimator_nodelet.cpp src/estimator/estimator_ros.cpp)
add_dependencies(uav_estimator_nodelet ${UAV_GENERATED_DEPS})
target_link_libraries(uav_estimator_nodelet uav_estimator uav_common ${catkin_LIBRARIES})
install(TARGETS uav_baro uav_estimator uav_estimator_nodelet
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

# Writes a bag (imu/data, baro/pressure, flow/twist, ground_truth/odom, ENU/FLU as the simulator
# publishes them) from a synthetic flight, for the replay rostest until simulator bags exist.
add_executable(make_estimator_bag src/estimator/make_estimator_bag.cpp)
install(TARGETS make_estimator_bag RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
add_dependencies(make_estimator_bag ${UAV_GENERATED_DEPS})
target_link_libraries(make_estimator_bag uav_estimator_synth uav_estimator ${catkin_LIBRARIES})

if(CATKIN_ENABLE_TESTING)
  # Nodelet in a real manager: ticks, frames, NaN, dt <= 0, backwards time jump (bag loop).
  add_rostest_gtest(test_estimator_nodelet test/estimator/estimator_nodelet.test
                    test/estimator/test_estimator_nodelet.cpp)
  target_link_libraries(test_estimator_nodelet ${catkin_LIBRARIES})
  add_dependencies(test_estimator_nodelet uav_estimator_nodelet ${UAV_GENERATED_DEPS})
  # Replay: rosbag play --clock of a recorded flight through the estimator, checked against
  # ground truth by estimator_replay_check (tolerances as params).
  set(UAV_EST_BAG ${CATKIN_DEVEL_PREFIX}/share/${PROJECT_NAME}/test_data/estimator_loop.bag)
  add_custom_command(OUTPUT ${UAV_EST_BAG}
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${CATKIN_DEVEL_PREFIX}/share/${PROJECT_NAME}/test_data
                     COMMAND make_estimator_bag --out ${UAV_EST_BAG} --duration 64 --seed 31
                     DEPENDS make_estimator_bag COMMENT "estimator: writing the replay bag")
  add_custom_target(estimator_replay_bag DEPENDS ${UAV_EST_BAG})
  add_executable(estimator_replay_check test/estimator/estimator_replay_check.cpp)
  install(TARGETS estimator_replay_check RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  add_dependencies(estimator_replay_check ${UAV_GENERATED_DEPS})
  target_link_libraries(estimator_replay_check uav_estimator_synth ${catkin_LIBRARIES} GTest::gtest)
  if(TARGET tests)
    add_dependencies(tests estimator_replay_bag estimator_replay_check)
  endif()
  add_rostest(test/estimator/estimator_replay.test ARGS bag:=${UAV_EST_BAG} name:=synthetic_loop
              DEPENDENCIES estimator_replay_bag estimator_replay_check uav_estimator_nodelet)
  # A simulator flight (hall, hover on truth, 1 m/s push at 15 s, seed 5; record_sim_bag.launch),
  # flow/twist added from its ground truth (make_estimator_bag --flow-from-bag).
  add_rostest(test/estimator/estimator_replay.test
              ARGS bag:=${CMAKE_CURRENT_SOURCE_DIR}/test/estimator/data/sim_hall_hover_push.bag
                   start_x:=2.5 start_y:=13.5 min_distance:=0.5 min_samples:=1900 name:=sim_hall
              DEPENDENCIES estimator_replay_check uav_estimator_nodelet)
  # A simulator wall-following flight with FlowNodelet's flow (hall, planner and controller on
  # truth, seed 7, 100 s, one loop): the drift check on real flow.
  add_rostest(test/estimator/estimator_replay.test
              ARGS bag:=${CMAKE_CURRENT_SOURCE_DIR}/test/estimator/data/sim_hall_wall_follow.bag
                   start_x:=2.5 start_y:=13.5 min_distance:=75 min_samples:=4800 name:=sim_wall_follow
              DEPENDENCIES estimator_replay_check uav_estimator_nodelet)
  # The replay bags are in time order (rosbag play falls behind on one that is not).
  catkin_run_tests_target("estimator" "bag_order" "estimator-bag_order.xml"
    COMMAND "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/estimator/check_bag_order.py --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/estimator-bag_order.xml ${UAV_EST_BAG} ${CMAKE_CURRENT_SOURCE_DIR}/test/estimator/data/sim_hall_hover_push.bag ${CMAKE_CURRENT_SOURCE_DIR}/test/estimator/data/sim_hall_wall_follow.bag"
    DEPENDENCIES estimator_replay_bag)
endif()

# Offline replay of a bag through the ROS-free estimator (no master), for analysis and tuning.
add_executable(estimator_replay_offline src/estimator/replay_bag_offline.cpp)
install(TARGETS estimator_replay_offline RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
target_link_libraries(estimator_replay_offline uav_estimator_synth uav_estimator ${catkin_LIBRARIES})
