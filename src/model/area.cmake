# model: identified quadrotor transfer functions, exact ZOH (ROS-free).
add_library(uav_model src/model/quadrotor_model.cpp src/model/state_space.cpp src/model/vehicle.cpp)
target_link_libraries(uav_model yaml-cpp)
if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_model test/model/test_model.cpp LIBS uav_model)
  uav_add_gtest(test_vehicle test/model/test_vehicle.cpp LIBS uav_model)
  if(TARGET test_vehicle)
    target_compile_definitions(test_vehicle PRIVATE UAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
endif()
install(TARGETS uav_model
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
