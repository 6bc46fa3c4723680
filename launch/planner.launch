<!-- Wall-following planner (WallFollowNodelet) in the given nodelet manager.
     scan + state -> reference (one per scan), planner/markers. -->
<launch>
  <arg name="manager" default="uav_manager" doc="nodelet manager to load into"/>
  <arg name="mode" default="wall_follow" doc="hover | wall_follow"/>
  <arg name="side" default="left" doc="followed wall: left | right"/>
  <arg name="height" default="1.5" doc="flight height [m]"/>
  <arg name="state" default="odom" doc="state topic the planner reads (ground_truth/odom for state_source:=truth)"/>
  <arg name="scan_topic" default="scan"/>
  <arg name="literal" default="false" doc="the paper's law as written"/>
  <arg name="step_at" default="-1" doc="mode hover: time [s] at which the hold point steps step_m along the state frame's x axis; negative = none"/>
  <arg name="step_m" default="1.0" doc="mode hover: the step [m], within [-5, 5]"/>
  <node pkg="nodelet" type="nodelet" name="wall_follow" args="load uav_indoor_nav/WallFollowNodelet $(arg manager) --no-bond" output="screen">
    <param name="mode" value="$(arg mode)"/>
    <param name="side" value="$(arg side)"/>
    <param name="height" value="$(arg height)"/>
    <param name="literal" value="$(arg literal)"/>
    <param name="step_at" value="$(arg step_at)"/>
    <param name="step_m" value="$(arg step_m)"/>
    <param name="base_frame" value="base_link"/>
    <remap from="odom" to="$(arg state)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
