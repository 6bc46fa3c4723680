<?xml version="1.0"?>
<package format="3">
  <name>uav_indoor_nav</name>
  <version>0.1.0</version>
  <description>
    Indoor quadrotor navigation without GPS or map: optical-flow velocity from a downward
    mono camera, a 50 Hz Kalman filter with barometer and accelerometer, laser wall following
    by an artificial potential field, controllers on identified models, and an MRPT-based
    simulator. Reproduces Wang, Cui, Phang, Chen, Lee, "A Mono-Camera and Scanning Laser Range
    Finder Based UAV Indoor Navigation System".
  </description>
  <maintainer email="dev@uav-indoor-nav.invalid">uav_indoor_nav developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>cv_bridge</depend>
  <depend>camera_calibration_parsers</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>rosbag</depend>
  <depend>topic_tools</depend>
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>libpcl-all-dev</depend>
  <depend>libceres-dev</depend>
  <depend>mrpt2</depend>
  <depend>yaml-cpp</depend>
  <depend>boost</depend>

  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rostopic</exec_depend>
  <exec_depend>rospkg</exec_depend>
  <!-- pymavlink (the MAVLink generator and the test autopilot) is not in Debian: scripts/install_deps.sh
       puts it in a virtual environment under catkin_ws/ (docs/mavlink.md). -->
  <exec_depend>rviz</exec_depend>

  <test_depend>roslaunch</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
