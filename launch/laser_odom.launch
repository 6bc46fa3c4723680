<!-- Loads LaserOdomNodelet (laser scan-matching odometry) into the manager.
     Topics (relative): scan, imu/data in; laser_odom/odom (nav_msgs/Odometry: pose in the
     laser_odom frame, twist = motion since the previous scan, with covariances) and
     laser_odom/status (uav_indoor_nav/LaserOdomStatus) out. See docs/laser_odometry.md. -->
<launch>
  <arg name="manager" default="uav_manager" doc="name of the nodelet manager to join"/>
  <arg name="keyframe_distance_m" default="0.5" doc="new keyframe after this translation [m]"/>
  <arg name="keyframe_angle_deg" default="15" doc="... or this rotation [deg]"/>
  <arg name="scan_topic" default="scan" doc="scan_planar with laser_height:=mirror"/>
  <arg name="level_scan" default="true" doc="level the scan with the IMU roll/pitch (false: the scanner is kept level, or the scans are planar as today's simulator makes them)"/>
  <node pkg="nodelet" type="nodelet" name="laser_odom" args="load uav_indoor_nav/LaserOdomNodelet $(arg manager) --no-bond" output="screen">
    <param name="keyframe_distance_m" value="$(arg keyframe_distance_m)"/>
    <param name="keyframe_angle_deg" value="$(arg keyframe_angle_deg)"/>
    <param name="level_scan" value="$(arg level_scan)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
