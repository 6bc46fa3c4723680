<!-- Identification excitation (docs/identification.md): loads uav_indoor_nav/ExcitationNodelet
     between the controller (remap its control/input to controller/hold_input) and the flight
     manager (controller/input). In mission it adds a sweep (or PRBS) on one channel, then a
     held-out PRBS, and stops for good if the vehicle leaves the box around where it started. -->
<launch>
  <arg name="manager" default="uav_manager" doc="nodelet manager to load into"/>
  <arg name="state" default="odom" doc="state for the box check: odom | ground_truth/odom"/>
  <arg name="channel" default="lat" doc="lat | lon | col | ped"/>
  <arg name="kind" default="sweep" doc="sweep | prbs"/>
  <arg name="f_min_hz" default="0.1"/>
  <arg name="f_max_hz" default="5.0"/>
  <arg name="amplitude" default="$(eval 0.02 if channel == 'col' else 0.08)" doc="stick amplitude"/>
  <arg name="max_amplitude" default="0.3" doc="enforced limit of the added stick"/>
  <arg name="fit_duration_s" default="90" doc="sweep length [s]"/>
  <arg name="validation_s" default="20" doc="held-out PRBS length [s]"/>
  <arg name="settle_s" default="2" doc="hover this long in mission first [s]"/>
  <arg name="box_half_m" default="2.5" doc="stop if farther than this horizontally from the start [m]"/>
  <arg name="box_half_height_m" default="1.0" doc="or vertically [m] (the estimate: a 6 Pa door step in the baro is 0.5 m)"/>
  <arg name="seed" default="1"/>
  <node pkg="nodelet" type="nodelet" name="identify" output="screen"
        args="load uav_indoor_nav/ExcitationNodelet $(arg manager)">
    <remap from="state" to="$(arg state)"/>
    <param name="channel" value="$(arg channel)"/>
    <param name="kind" value="$(arg kind)"/>
    <param name="f_min_hz" value="$(arg f_min_hz)"/>
    <param name="f_max_hz" value="$(arg f_max_hz)"/>
    <param name="amplitude" value="$(arg amplitude)"/>
    <param name="max_amplitude" value="$(arg max_amplitude)"/>
    <param name="fit_duration_s" value="$(arg fit_duration_s)"/>
    <param name="validation_s" value="$(arg validation_s)"/>
    <param name="settle_s" value="$(arg settle_s)"/>
    <param name="fade_s" value="$(eval min(2.0, float(arg('fit_duration_s')) / 4.0))"/>
    <param name="box_half_m" value="$(arg box_half_m)"/>
    <param name="box_half_height_m" value="$(arg box_half_height_m)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>
