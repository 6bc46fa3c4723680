# model: identified quadrotor transfer functions, exact ZOH (ROS-free).
add_library(uav_model src/model/quadrotor_model.cpp src/model/state_space.cpp)
if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_model test/model/test_model.cpp LIBS uav_model)
endif()
install(TARGETS uav_model
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
