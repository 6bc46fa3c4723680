<!-- MirrorHeightNodelet: height from the laser's height mirror (config/laser_mirror.yaml).
     scan + imu/data in; range/down (fused by the estimator as a height) and scan_planar (the
     scan without the mirror beams, for the planner and the laser odometry) out. -->
<launch>
  <arg name="manager" default="uav_manager" doc="nodelet manager to load into"/>
  <arg name="scan_topic" default="scan" doc="the raw scan, mirror beams included"/>
  <arg name="mirror_file" default="$(find uav_indoor_nav)/config/laser_mirror.yaml"/>
  <arg name="max_spread_m" default="0.06" doc="beams whose heights differ by more give none (a step under them) [m]"/>
  <arg name="warn_period_s" default="5.0" doc="at most one warning of each kind per this many wall seconds (0: every one)"/>
  <node pkg="nodelet" type="nodelet" name="mirror_height" args="load uav_indoor_nav/MirrorHeightNodelet $(arg manager) --no-bond" output="screen">
    <rosparam command="load" file="$(arg mirror_file)"/>
    <param name="max_spread_m" value="$(arg max_spread_m)"/>
    <param name="warn_period_s" value="$(arg warn_period_s)"/>
    <param name="base_frame" value="base_link"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
