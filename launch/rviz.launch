<!-- rviz for the off-board machine: map, scan, camera image, estimated and true paths,
     planner markers. Point ROS_MASTER_URI at the vehicle (or the simulator) first. -->
<launch>
  <arg name="config" default="$(find uav_indoor_nav)/config/uav_indoor_nav.rviz"/>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" output="log"/>
</launch>
