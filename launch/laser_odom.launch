<!-- Loads LaserOdomNodelet (laser scan-matching odometry) into the manager.
     Topics (relative): scan, imu/data in; laser_odom/odom (nav_msgs/Odometry: pose in the
     laser_odom frame, twist = motion since the previous scan, with covariances) and
     laser_odom/status (uav_indoor_nav/LaserOdomStatus) out. See docs/laser_odometry.md. -->
<launch>
  <arg name="manager" default="uav_manager" doc="name of the nodelet manager to join"/>
  <arg name="keyframe_distance_m" default="2.0" doc="new keyframe after this translation [m]"/>
  <arg name="keyframe_angle_deg" default="30" doc="... or this rotation [deg]"/>
  <arg name="keyframe_max_age_s" default="20" doc="... or this long [s]"/>
  <arg name="keyframe_symmetric" default="true" doc="a switch's relative pose as the mean of the match both ways"/>
  <arg name="scan_topic" default="scan" doc="scan_planar with laser_height:=mirror"/>
  <arg name="profile_step_m" default="0" doc="the match is shifted by this along each axis and re-associated; where the cost rises less than the Hessian says, the covariance is widened [m] (0: Hessian only)"/>
  <arg name="max_normal_angle_deg" default="45" doc="a scan point is associated only with keyframe points whose line normal is within this of its own [deg] (180: any)"/>
  <arg name="level_scan" default="true" doc="level the scan with the IMU roll/pitch (false: the scanner is kept level, or the scans are planar as today's simulator makes them)"/>
  <arg name="lever_arm_compensation" default="true" doc="report base_link's motion: the laser's mount offset (TF base_frame &lt;- the scan's frame), tilted by the IMU roll/pitch, taken out (false: the laser's own motion)"/>
  <arg name="use_mount_rotation" default="false" doc="turn the points by TF's mount rotation (base_frame &lt;- the scan's frame) before the levelling: a laser mounted yawed, tilted or upside down (false: taken as level and yaw-aligned; a turned mount gets one warning)"/>
  <node pkg="nodelet" type="nodelet" name="laser_odom" args="load uav_indoor_nav/LaserOdomNodelet $(arg manager) --no-bond" output="screen">
    <param name="keyframe_distance_m" value="$(arg keyframe_distance_m)"/>
    <param name="keyframe_angle_deg" value="$(arg keyframe_angle_deg)"/>
    <param name="keyframe_max_age_s" value="$(arg keyframe_max_age_s)"/>
    <param name="keyframe_symmetric" value="$(arg keyframe_symmetric)"/>
    <param name="level_scan" value="$(arg level_scan)"/>
    <param name="lever_arm_compensation" value="$(arg lever_arm_compensation)"/>
    <param name="use_mount_rotation" value="$(arg use_mount_rotation)"/>
    <param name="profile_step_m" value="$(arg profile_step_m)"/>
    <param name="max_normal_angle_deg" value="$(arg max_normal_angle_deg)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
