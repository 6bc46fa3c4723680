<!-- Records a short simulator flight for the estimator's replay test (see src/estimator/README.md):
     hover on ground truth with a push, imu/data, baro/pressure, ground_truth/odom and the camera
     frame times (camera/camera_info; flow/twist is added from them by make_estimator_bag
     flow-from-bag until the flow nodelet is in main). Ends by itself after `duration`. -->
<launch>
  <arg name="duration" default="40"/>
  <arg name="push_at" default="15"/>
  <arg name="seed" default="5"/>
  <arg name="out" default="/tmp/estimator_sim.bag"/>
  <arg name="results_dir" default="/tmp/estimator_sim"/>
  <arg name="real_time_factor_limit" default="1.0" doc="cap the simulator so rosbag record keeps every message (0: no cap)"/>
  <arg name="estimator" default="false" doc="also run EstimatorNodelet in the loop (lockstep check) and record odom"/>
  <param name="use_sim_time" value="true"/>
  <include file="$(find uav_indoor_nav)/launch/manager.launch"/>
  <include file="$(find uav_indoor_nav)/launch/simulator.launch">
    <arg name="seed" value="$(arg seed)"/>
    <arg name="push_at" value="$(arg push_at)"/>
    <arg name="real_time_factor_limit" value="$(arg real_time_factor_limit)"/>
    <arg name="start_after_publishers" value="[control/input, metrics/progress]"/>
    <arg name="duration" value="$(eval float(arg('duration')) + 2.0)"/>
  </include>
  <include file="$(find uav_indoor_nav)/launch/controller.launch">
    <arg name="state" value="ground_truth/odom"/>
  </include>
  <node pkg="uav_indoor_nav" type="metrics_node.py" name="metrics" output="screen" required="true">
    <param name="duration" value="$(arg duration)"/>
    <param name="results_dir" value="$(arg results_dir)"/>
    <param name="mode" value="hover"/>
    <param name="state_source" value="truth"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="push_at" value="$(arg push_at)"/>
  </node>
  <include if="$(arg estimator)" file="$(find uav_indoor_nav)/launch/estimator.launch">
    <arg name="initial_height" value="1.5"/>
  </include>
  <node pkg="rosbag" type="record" name="record" output="log"
        args="-O $(arg out) /clock /tf_static imu/data baro/pressure ground_truth/odom camera/camera_info odom"/>
</launch>
