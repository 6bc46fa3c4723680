<!-- EstimatorNodelet in the shared manager: imu/data, baro/pressure, flow/twist -> odom + TF odom->base_link.
     initial_height: the height [m] at start (the simulator starts hovering at the flight height);
     filter: paper (the paper's KF, eq. 14) or bias (with accelerometer-bias state). -->
<launch>
  <arg name="manager" default="uav_manager"/>
  <arg name="filter" default="bias"/>
  <arg name="initial_height" default="0.0"/>
  <arg name="p0" default="0.0" doc="reference pressure [Pa]; 0: mean of the first samples at rest"/>
  <arg name="publish_tf" default="true"/>
  <arg name="use_laser" default="true" doc="bias filter: fuse laser_odom/odom (velocity, heading, laser/flow height)"/>
  <arg name="flow_climb" default="true" doc="bias filter: fuse the flow's climb rate (body z velocity); the baro offset is then estimated from the start"/>
  <arg name="use_floor" default="false" doc="the estimate never reads below floor_height (a flight below the take-off floor needs false)"/>
  <arg name="floor_height" default="0.0" doc="[m] the body's height standing on the floor"/>
  <arg name="climb_max_rate" default="1.0" doc="[m/s] the flow climb rate is not used beyond this climb or descent rate"/>
  <arg name="baro_offset_tau" default="8.0" doc="[s] the baro offset's correlation time (Gauss-Markov); 0: a random walk"/>
  <arg name="history" default="0.3" doc="[s of stamp time] how late a measurement may arrive; a bag played at rate R
       delivers one late by the same wall time R times older"/>
  <arg name="laser_jump_window" default="0.25" doc="[s] a gated laser position beyond the gate from any innovation within this time is a jump of the chain: its streak is never forced (0: the previous position only)"/>
  <node pkg="nodelet" type="nodelet" name="estimator" args="load uav_indoor_nav/EstimatorNodelet $(arg manager) --no-bond" output="screen">
    <param name="filter" value="$(arg filter)"/>
    <param name="initial_height" value="$(arg initial_height)"/>
    <param name="p0" value="$(arg p0)"/>
    <param name="publish_tf" value="$(arg publish_tf)"/>
    <param name="use_laser" value="$(arg use_laser)"/>
    <param name="history" value="$(arg history)"/>
    <param name="use_flow_climb" value="$(arg flow_climb)"/>
    <param name="baro_offset_tau" value="$(arg baro_offset_tau)"/>
    <param name="climb_max_rate" value="$(arg climb_max_rate)"/>
    <param name="use_floor" value="$(arg use_floor)"/>
    <param name="floor_height" value="$(arg floor_height)"/>
    <param name="laser_jump_window" value="$(arg laser_jump_window)"/>
    <param name="odom_frame" value="odom"/>
    <param name="base_frame" value="base_link"/>
  </node>
</launch>
