# simulator: targets of this area (ROS-free library, nodelet, tests); paths relative to the package root.
# World: map_server YAML + image, MRPT grid, clearance (ROS-free).
add_library(uav_world src/simulator/world.cpp)
target_link_libraries(uav_world mrpt::maps yaml-cpp ${OpenCV_LIBRARIES})

# Sensors: laser, camera (headless EGL), IMU/AHRS, barometer (ROS-free).
add_library(uav_sim_sensors src/simulator/sensors.cpp)
target_link_libraries(uav_sim_sensors uav_world uav_model mrpt::maps mrpt::obs mrpt::opengl yaml-cpp ${OpenCV_LIBRARIES})

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_sim_world test/simulator/test_world.cpp LIBS uav_world)
  uav_add_gtest(test_sim_sensors test/simulator/test_sensors.cpp LIBS uav_sim_sensors)
endif()
