# estimator: targets of this area (ROS-free library, nodelet, tests); paths relative to the package root.
# ROS-free core: barometer height (eq. 13), the paper's KF (eq. 14) and the bias variant, the
# 50 Hz estimator with delayed-measurement handling.
add_library(uav_estimator src/estimator/baro_height.cpp src/estimator/kalman_filter.cpp
            src/estimator/state_estimator.cpp)
# Synthetic logs from the identified model (Q/R identification, accuracy tests, bench, bags).
add_library(uav_estimator_synth src/estimator/synthetic_flight.cpp)
target_link_libraries(uav_estimator_synth uav_estimator uav_model)

add_executable(bench_estimator src/estimator/bench_estimator.cpp)
target_link_libraries(bench_estimator uav_estimator_synth uav_estimator)

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_estimator_filter test/estimator/test_kalman_filter.cpp LIBS uav_estimator)
  uav_add_gtest(test_estimator_core test/estimator/test_state_estimator.cpp LIBS uav_estimator)
  uav_add_gtest(test_estimator_accuracy test/estimator/test_accuracy.cpp LIBS uav_estimator_synth uav_estimator)
endif()
