cmake_minimum_required(VERSION 3.16)
project(uav_indoor_nav)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  camera_calibration_parsers cv_bridge diagnostic_msgs diagnostic_updater dynamic_reconfigure
  geometry_msgs message_generation nav_msgs nodelet pluginlib
  rosbag roscpp rosgraph_msgs sensor_msgs std_msgs std_srvs tf2 tf2_eigen
  tf2_ros topic_tools visualization_msgs)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video calib3d)
find_package(PCL REQUIRED COMPONENTS common sample_consensus)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(mrpt-maps REQUIRED)
find_package(mrpt-opengl REQUIRED)
find_package(mrpt-obs REQUIRED)

add_message_files(FILES ControlInput.msg FlightState.msg FlowStatus.msg LaserOdomStatus.msg Reference.msg)
add_service_files(FILES FlightCommand.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

# dynamic_reconfigure definitions of the nodelets (generated before catkin_package).
generate_dynamic_reconfigure_options(cfg/Controller.cfg cfg/Estimator.cfg cfg/Flow.cfg cfg/WallFollow.cfg)

catkin_package(CATKIN_DEPENDS
  camera_calibration_parsers cv_bridge diagnostic_msgs diagnostic_updater dynamic_reconfigure
  geometry_msgs message_runtime nav_msgs nodelet pluginlib
  rosbag roscpp rosgraph_msgs sensor_msgs std_msgs std_srvs tf2 tf2_eigen
  tf2_ros topic_tools visualization_msgs)

include_directories(include ${catkin_INCLUDE_DIRS})
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
endif()

# Targets generated code depends on (messages, dynamic_reconfigure headers).
set(UAV_GENERATED_DEPS ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})

# A ROS-free gtest: uav_add_gtest(name sources... [LIBS libs...]). Debian's catkin links
# GTest::gtest only, so the main comes from gtest_main.
function(uav_add_gtest name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  catkin_add_gtest(${name} ${ARG_UNPARSED_ARGUMENTS})
  if(TARGET ${name})
    target_link_libraries(${name} ${ARG_LIBS} GTest::gtest_main)
  endif()
endfunction()

# One file per area: a ROS-free library under src/<area>/, its nodelet, its tests.
# Paths inside are relative to this directory (include(), not add_subdirectory()).
include(src/common/area.cmake)
include(src/model/area.cmake)
include(src/controller/area.cmake)
include(src/ident/area.cmake)
include(src/simulator/area.cmake)
include(src/flow/area.cmake)
include(src/estimator/area.cmake)
include(src/planner/area.cmake)
include(src/laser_odom/area.cmake)
include(src/system/area.cmake)
include(src/mavlink/area.cmake)
include(src/flight/area.cmake)

if(CATKIN_ENABLE_TESTING)
  roslaunch_add_file_check(launch IGNORE_UNSET_ARGS)  # replay.launch requires bag:= and duration:=
endif()

install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config launch worlds DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
