<!-- Loads FlowNodelet (optical-flow velocity from the downward camera) into the manager.
     Topics (relative): camera/image_raw, camera/camera_info, imu/data, odom, baro/pressure in;
     flow/twist, flow/status out. Parameters: cfg/Flow.cfg (dynamic_reconfigure) and below. -->
<launch>
  <arg name="manager" default="uav_manager" doc="name of the nodelet manager to join"/>
  <arg name="method" default="joint" doc="translation estimator: paper | constrained | joint"/>
  <arg name="rotation_source" default="gyro" doc="rotation between frames: attitude (eq. 11) | gyro"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="camera_frame" default="camera_optical"/>
  <arg name="baro_initial_height_m" default="1.5" doc="height of the first baro sample (used until odom exists)"/>
  <arg name="imu_wait_s" default="0.1" doc="stamp time an image waits for imu/data covering it [s] (docs/flow.md)"/>
  <arg name="time_offset_s" default="0.0" doc="camera-IMU clock offset, t_imu = t_image + time_offset_s [s] (the start value when estimated)"/>
  <arg name="estimate_time_offset" default="false" doc="correct time_offset_s online from the velocity's roughness (docs/flow.md; sim.launch and onboard.launch turn it on in mode identify)"/>
  <node pkg="nodelet" type="nodelet" name="flow" args="load uav_indoor_nav/FlowNodelet $(arg manager) --no-bond" output="screen">
    <param name="method" value="$(arg method)"/>
    <param name="rotation_source" value="$(arg rotation_source)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
    <param name="baro_initial_height_m" value="$(arg baro_initial_height_m)"/>
    <param name="imu_wait_s" value="$(arg imu_wait_s)"/>
    <param name="time_offset_s" value="$(arg time_offset_s)"/>
    <param name="estimate_time_offset" value="$(arg estimate_time_offset)"/>
  </node>
</launch>
