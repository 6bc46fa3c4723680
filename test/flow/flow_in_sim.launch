<!-- An in-simulator accuracy flight of the flow sensor: sim.launch (which loads flow.launch)
     with the flow estimator's method and rotation source overridden. metrics.json gets
     flow_velocity_rmse_mps and flow_valid_fraction.
     roslaunch <full path>/test/flow/flow_in_sim.launch floor_texture:=... push_at:=4 -->
<launch>
  <arg name="world" default="$(find uav_indoor_nav)/worlds/hall.yaml"/>
  <arg name="floor_texture" default=""/>
  <arg name="mode" default="hover"/>
  <arg name="state_source" default="truth"/>
  <arg name="duration" default="20"/>
  <arg name="seed" default="1"/>
  <arg name="push_at" default="4"/>
  <arg name="results_dir" default="$(env HOME)/.ros/uav_indoor_nav/results"/>
  <arg name="method" default="joint"/>
  <arg name="rotation_source" default="gyro"/>
  <include file="$(find uav_indoor_nav)/launch/sim.launch">
    <arg name="start" value="air"/>  <!-- hovering from t = 0 (no take-off) -->
    <arg name="world" value="$(arg world)"/>
    <arg name="floor_texture" value="$(arg floor_texture)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="state_source" value="$(arg state_source)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="push_at" value="$(arg push_at)"/>
    <arg name="results_dir" value="$(arg results_dir)"/>
    <arg name="record" value="false"/>
  </include>
  <!-- set after flow.launch's own, so these win -->
  <param name="flow/method" value="$(arg method)"/>
  <param name="flow/rotation_source" value="$(arg rotation_source)"/>
</launch>
