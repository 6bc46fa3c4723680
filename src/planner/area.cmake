# planner: targets of this area (ROS-free library, nodelet, tests); paths relative to the package root.
# Wall-following planner (paper V): APF eq. 15-17, PCL RANSAC wall line, heading law.
add_library(uav_planner src/planner/wall_follow.cpp)
target_link_libraries(uav_planner ${PCL_LIBRARIES})

add_library(uav_planner_nodelet src/planner/wall_follow_nodelet.cpp)
target_link_libraries(uav_planner_nodelet uav_planner ${catkin_LIBRARIES})
add_dependencies(uav_planner_nodelet ${UAV_GENERATED_DEPS})

# make bench: per-scan time of the planner on 1081-beam scans.
add_executable(bench_planner src/planner/bench_planner.cpp)
target_link_libraries(bench_planner uav_planner)

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_wall_follow test/planner/test_wall_follow.cpp LIBS uav_planner)
  uav_add_gtest(test_wall_follow_loop test/planner/test_wall_follow_loop.cpp
    LIBS uav_planner uav_model ${OpenCV_LIBRARIES} yaml-cpp)
  # Tuning / measuring tool on the same harness (not a test): planner_loop <world.yaml|hall|...>
  add_executable(planner_loop test/planner/planner_loop.cpp)
  target_link_libraries(planner_loop uav_planner uav_model ${OpenCV_LIBRARIES} yaml-cpp)
  add_rostest_gtest(test_wall_follow_nodelet test/planner/wall_follow_nodelet.test
    test/planner/test_wall_follow_nodelet.cpp)
  target_link_libraries(test_wall_follow_nodelet ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_wall_follow_nodelet ${UAV_GENERATED_DEPS})
endif()
