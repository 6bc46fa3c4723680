# common: frame conventions (header-only, ROS-free).
if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_frames test/common/test_frames.cpp)
endif()
