<!-- SimulatorNodelet in the nodelet manager $(arg manager) (start it with manager.launch, or
     standalone:=true to start one here). Needs /use_sim_time = true (set here). -->
<launch>
  <arg name="manager" default="uav_manager" doc="nodelet manager to load into"/>
  <arg name="standalone" default="false" doc="true: start a nodelet manager named $(arg manager) here"/>
  <arg name="world" default="$(find uav_indoor_nav)/worlds/hall.yaml" doc="map_server YAML of the world"/>
  <arg name="floor_texture" default="" doc="image that overrides the world's floor_texture (empty: the world's)"/>
  <arg name="seed" default="1" doc="seed of every sensor noise"/>
  <arg name="push_at" default="-1" doc="sim time [s] of a 1 m/s horizontal velocity kick; negative: none"/>
  <arg name="push_speed" default="1.0" doc="[m/s]"/>
  <arg name="push_direction" default="1.5707963" doc="map-frame (ENU) direction of the kick [rad]"/>
  <arg name="push_duration" default="0.1" doc="[s] the kick is a shove this long, felt by the IMU (0: an instantaneous jump)"/>
  <arg name="camera_info_url" default="file://$(find uav_indoor_nav)/config/camera_down.yaml" doc="camera_calibration_parsers YAML (file:// or a path)"/>
  <arg name="realism" default="real" doc="realism profile: config/realism/NAME.yaml (real | ideal)"/>
  <arg name="realism_file" default="$(find uav_indoor_nav)/config/realism/$(arg realism).yaml" doc="realism profile YAML (overrides realism)"/>
  <arg name="vehicle" default="$(eval 'paper' if realism == 'ideal' else 'airframe_a')" doc="airframe flown: config/vehicles/NAME.yaml (default: airframe_a, paper with realism:=ideal)"/>
  <arg name="vehicle_file" default="$(find uav_indoor_nav)/config/vehicles/$(arg vehicle).yaml" doc="vehicle YAML (overrides vehicle)"/>
  <arg name="lockstep" default="true" doc="wait for flow/status, reference, laser_odom/status, odom, control/input while they have publishers"/>
  <arg name="lockstep_timeout" default="2.0" doc="wall-clock seconds before a lockstep wait gives up with a warning"/>
  <arg name="flight_height" default="1.5" doc="start height [m], hovering"/>
  <arg name="noise" default="true" doc="false: every sensor noise off (geometry tests only)"/>
  <arg name="camera" default="true" doc="false: no camera rendering (no camera/image_raw, no flow lockstep)"/>
  <arg name="faults" default="" doc="YAML of scripted sensor faults (src/simulator/fault_injector.h); empty: none"/>
  <arg name="range" default="none" doc="downward rangefinder on range/down: none | tof (4 m, 1 cm, 10 Hz)"/>
  <arg name="laser_height" default="none" doc="none | mirror: a mirror deflects the first scan beams to the floor (config/laser_mirror.yaml)"/>
  <arg name="mirror_file" default="$(find uav_indoor_nav)/config/laser_mirror.yaml"/>
  <arg name="duration" default="0" doc="sim seconds after which stepping stops (0: never)"/>
  <arg name="real_time_factor_limit" default="0" doc="cap on sim/wall speed (0: as fast as the CPU allows)"/>
  <arg name="start_after_publishers" default="[]" doc="YAML list of topics that must have a publisher before stepping starts, e.g. [control/input, flow/status, reference]"/>
  <arg name="start_timeout" default="30.0" doc="wall seconds to wait for start_after_publishers (loading every nodelet on a busy machine takes a while)"/>
  <arg name="start_delay" default="1.0" doc="wall seconds to wait after they appeared (connections settle)"/>

  <param name="/use_sim_time" value="true"/>
  <node if="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true"/>
  <!-- Every nodelet loader runs without a bond (the no-bond option): under CPU load the bond's wall-clock heartbeats from a busy manager
       came late, the loader exited "cleanly" and roslaunch ended the flight (seen on a 2-core
       machine with two flights and a build: 7 of 8 flights cut at 33-114 s). -->
  <node pkg="nodelet" type="nodelet" name="simulator" args="load uav_indoor_nav/SimulatorNodelet $(arg manager) --no-bond"
        output="screen" required="true">
    <param name="world" value="$(arg world)"/>
    <param name="floor_texture" value="$(arg floor_texture)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="push_at" value="$(arg push_at)"/>
    <param name="push_speed" value="$(arg push_speed)"/>
    <param name="push_direction" value="$(arg push_direction)"/>
    <param name="push_duration" value="$(arg push_duration)"/>
    <param name="camera_info_url" value="$(arg camera_info_url)"/>
    <param name="realism_file" value="$(arg realism_file)"/>
    <param name="vehicle_file" value="$(arg vehicle_file)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="lockstep_timeout" value="$(arg lockstep_timeout)"/>
    <param name="flight_height" value="$(arg flight_height)"/>
    <param name="noise" value="$(arg noise)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="faults" value="$(arg faults)"/>
    <param name="range_down" value="$(arg range)"/>
    <param name="laser_height" value="$(arg laser_height)"/>
    <rosparam if="$(eval laser_height == 'mirror')" command="load" file="$(arg mirror_file)"/>
    <param name="real_time_factor_limit" value="$(arg real_time_factor_limit)"/>
    <rosparam param="start_after_publishers" subst_value="true">$(arg start_after_publishers)</rosparam>
    <param name="start_timeout" value="$(arg start_timeout)"/>
    <param name="start_delay" value="$(arg start_delay)"/>
  </node>
</launch>
