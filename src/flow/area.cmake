# flow: optical-flow velocity from the downward camera (paper IV-A, eq. 9-12).
# ROS-free library, synthetic-floor helper (tests, bench), nodelet, tests, benchmark.
add_library(uav_flow src/flow/feature_tracker.cpp src/flow/flow_velocity.cpp
  src/flow/plane_homography.cpp src/flow/stamped_buffer.cpp src/flow/time_offset.cpp)
target_link_libraries(uav_flow ${OpenCV_LIBS} Ceres::ceres)

add_library(uav_flow_synthetic src/flow/synthetic_floor.cpp)
target_link_libraries(uav_flow_synthetic uav_flow ${OpenCV_LIBS})

add_executable(bench_flow src/flow/bench_flow.cpp)
target_link_libraries(bench_flow uav_flow uav_flow_synthetic ${OpenCV_LIBS})

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_flow_geometry test/flow/test_flow_geometry.cpp LIBS uav_flow ${OpenCV_LIBS})
  uav_add_gtest(test_flow_pipeline test/flow/test_flow_pipeline.cpp
    LIBS uav_flow uav_flow_synthetic ${OpenCV_LIBS})
  uav_add_gtest(test_flow_timing test/flow/test_flow_timing.cpp
    LIBS uav_flow uav_flow_synthetic ${OpenCV_LIBS})
endif()

add_library(uav_flow_nodelet src/flow/flow_nodelet.cpp src/flow/flow_ros.cpp)
target_link_libraries(uav_flow_nodelet uav_flow uav_estimator uav_common ${catkin_LIBRARIES} ${OpenCV_LIBS})
add_dependencies(uav_flow_nodelet ${UAV_GENERATED_DEPS})

install(TARGETS uav_flow uav_flow_nodelet uav_flow_synthetic
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS bench_flow RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  add_rostest_gtest(test_flow_nodelet test/flow/flow_nodelet.test test/flow/test_flow_nodelet.cpp)
  if(TARGET test_flow_nodelet)
    target_link_libraries(test_flow_nodelet uav_flow_synthetic uav_flow ${catkin_LIBRARIES}
      ${OpenCV_LIBS} GTest::gtest)
    add_dependencies(test_flow_nodelet ${UAV_GENERATED_DEPS} uav_flow_nodelet)
  endif()
endif()

if(CATKIN_ENABLE_TESTING)
  add_rostest_gtest(test_flow_imu_delay test/flow/flow_imu_delay.test test/flow/test_flow_imu_delay.cpp)
  if(TARGET test_flow_imu_delay)
    target_link_libraries(test_flow_imu_delay uav_flow_synthetic uav_flow ${catkin_LIBRARIES}
      ${OpenCV_LIBS} GTest::gtest)
    add_dependencies(test_flow_imu_delay ${UAV_GENERATED_DEPS} uav_flow_nodelet)
  endif()
endif()
