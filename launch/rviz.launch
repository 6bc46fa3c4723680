<!-- rviz for the off-board machine: map, scan, the offboard camera stream, estimated and true
     paths, planner markers. The same as offboard.launch (kept for existing scripts); point
     ROS_MASTER_URI at the vehicle (or the simulator) and set ROS_IP first (docs/network.md). -->
<launch>
  <arg name="config" default="$(find uav_indoor_nav)/config/uav_indoor_nav.rviz"/>
  <arg name="headless" default="false" doc="run rviz under xvfb-run (no display)"/>
  <include file="$(find uav_indoor_nav)/launch/offboard.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="headless" value="$(arg headless)"/>
  </include>
</launch>
