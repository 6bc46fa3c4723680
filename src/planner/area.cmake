# planner: targets of this area (ROS-free library, nodelet, tests); paths relative to the package root.
# Wall-following planner (paper V): APF eq. 15-17, PCL RANSAC wall line, heading law.
add_library(uav_planner src/planner/wall_follow.cpp)
target_link_libraries(uav_planner ${PCL_LIBRARIES})

add_library(uav_planner_nodelet src/planner/wall_follow_nodelet.cpp)
target_link_libraries(uav_planner_nodelet uav_planner uav_common ${catkin_LIBRARIES})
add_dependencies(uav_planner_nodelet ${UAV_GENERATED_DEPS})

# make bench: per-scan time of the planner on 1081-beam scans.
add_executable(bench_planner src/planner/bench_planner.cpp)
target_link_libraries(bench_planner uav_planner)

# The planner offline on a recorded flight's scans and states (docs/planner_floors.md).
add_executable(planner_replay src/planner/planner_replay.cpp)
target_link_libraries(planner_replay uav_planner ${catkin_LIBRARIES})
add_dependencies(planner_replay ${UAV_GENERATED_DEPS})

install(TARGETS uav_planner uav_planner_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS bench_planner planner_replay RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_wall_follow test/planner/test_wall_follow.cpp LIBS uav_planner)
  uav_add_gtest(test_planner_replay test/planner/test_planner_replay.cpp LIBS uav_planner ${catkin_LIBRARIES})
  if(TARGET test_planner_replay)
    target_compile_definitions(test_planner_replay PRIVATE UAV_REPLAY_TOOL="$<TARGET_FILE:planner_replay>")
    add_dependencies(test_planner_replay planner_replay ${UAV_GENERATED_DEPS})
  endif()
  uav_add_gtest(test_wall_follow_loop test/planner/test_wall_follow_loop.cpp
    LIBS uav_planner uav_model uav_controller uav_sim_sensors ${OpenCV_LIBRARIES} yaml-cpp)
  if(TARGET test_wall_follow_loop)
    target_compile_definitions(test_wall_follow_loop PRIVATE UAV_WORLDS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/worlds"
      UAV_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config")
  endif()
  # Tuning / measuring tool on the same harness (not a test): planner_loop <world.yaml|hall|...>
  add_executable(planner_loop test/planner/planner_loop.cpp)
  install(TARGETS planner_loop RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  target_link_libraries(planner_loop uav_planner uav_model uav_controller uav_sim_sensors ${OpenCV_LIBRARIES} yaml-cpp)
  target_compile_definitions(planner_loop PRIVATE UAV_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config")
  add_rostest_gtest(test_wall_follow_nodelet test/planner/wall_follow_nodelet.test
    test/planner/test_wall_follow_nodelet.cpp)
  target_link_libraries(test_wall_follow_nodelet ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_wall_follow_nodelet ${UAV_GENERATED_DEPS})
  add_rostest(test/planner/wall_follow_nodelet_hover.test DEPENDENCIES test_wall_follow_nodelet)
  add_rostest(test/planner/wall_follow_nodelet_step.test DEPENDENCIES test_wall_follow_nodelet)
  add_rostest(test/planner/wall_follow_nodelet_step_bad.test DEPENDENCIES test_wall_follow_nodelet)
  # Short closed loop in the real simulator on ground truth (full loops: test/planner/run_loops.sh).
  add_rostest(test/planner/wall_follow_truth.test)
endif()

if(CATKIN_ENABLE_TESTING)
  # Wall-following metrics of scripts/metrics_node.py (pure numpy/scipy).
  add_rostest(test/planner/wall_metrics.test)
  # Short flight in a real-floor world (lab_ring, 1.6 m corridor) on ground truth.
  add_rostest(test/planner/wall_follow_floors.test)
endif()
