<!-- Identification flight (docs/identify.md): IdentifyNodelet between the controller
     (controller/input_raw) and the flight manager (controller/input). From a steady hover in
     mission it adds a frequency sweep and then a PRBS to one stick channel at a time, within an
     excursion box and a tilt limit, and publishes ident/excitation and ident/status (latched).
     sim.launch / onboard.launch mode:=identify include it and remap the controller's output. -->
<launch>
  <arg name="manager" default="uav_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find uav_indoor_nav)/config/identify.yaml" doc="session YAML (per-channel defaults)"/>
  <arg name="state" default="odom" doc="state for the box, tilt and steadiness: the onboard estimate (odom)"/>
  <arg name="ident_channels" default="" doc="channels in order, e.g. &quot;lat lon col ped&quot;; empty: the config's"/>
  <arg name="ident_sweep_s" default="" doc="sweep duration of every channel [s]; empty: the config's"/>
  <arg name="ident_prbs_s" default="" doc="PRBS duration of every channel [s]; empty: the config's"/>
  <arg name="ident_amplitude" default="" doc="sweep and PRBS amplitude of every channel [stick] (raises max_amplitude to it); empty: the config's"/>
  <arg name="ident_box_m" default="" doc="horizontal half size of the excursion box [m]; empty: the config's"/>
  <node pkg="nodelet" type="nodelet" name="identify" output="screen"
        args="load uav_indoor_nav/IdentifyNodelet $(arg manager) --no-bond">
    <rosparam command="load" file="$(arg config)"/>
    <param if="$(eval ident_channels != '')" name="channels" type="str" value="$(arg ident_channels)"/>
    <param if="$(eval ident_sweep_s != '')" name="sweep_s" type="double" value="$(arg ident_sweep_s)"/>
    <param if="$(eval ident_prbs_s != '')" name="prbs_s" type="double" value="$(arg ident_prbs_s)"/>
    <param if="$(eval ident_amplitude != '')" name="amplitude" type="double" value="$(arg ident_amplitude)"/>
    <param if="$(eval ident_box_m != '')" name="box_horizontal_m" type="double" value="$(arg ident_box_m)"/>
    <remap from="odom" to="$(arg state)"/>
  </node>
</launch>
