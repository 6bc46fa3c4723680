<!-- One simulated flight (DESIGN.md "Running a flight"): ONE nodelet manager with the simulator
     and the onboard nodelets, a metrics node that ends the flight after `duration` sim seconds
     and writes <results_dir>/metrics.json and trajectory.png, and optionally a bag.
     roslaunch uav_indoor_nav sim.launch world:=... mode:=hover state_source:=truth duration:=20 -->
<launch>
  <arg name="world" default="$(find uav_indoor_nav)/worlds/hall.yaml" doc="map_server YAML of the world"/>
  <arg name="floor_texture" default="" doc="floor image; overrides the world's floor_texture"/>
  <arg name="mode" default="wall_follow"
       doc="wall_follow | hover | identify (identification flight: the planner hovers, IdentifyNodelet excites one channel at a time; docs/identify.md)"/>
  <arg name="side" default="left" doc="wall to follow: left | right"/>
  <arg name="start" default="floor"
       doc="floor: on the floor, disarmed; the flight manager arms, takes off, flies the mission and lands before duration. air: hovering at the flight height in mission from t = 0 (the earlier flights)"/>
  <arg name="height" default="1.5" doc="flight height [m] (take-off target, planner reference, start:=air hover), 0.3..3"/>
  <arg name="faults" default="" doc="YAML of scripted sensor faults (docs/flight.md); empty: none"/>
  <arg name="takeoff_at" default="1.0" doc="start:=floor: arm and take off at this sim time [s]"/>
  <arg name="literal" default="false" doc="the planner's literal paper law (no real-floor rules)"/>
  <arg name="state_source" default="estimate"
       doc="what the planner and controller are fed: estimate (odom) | truth (ground_truth/odom)"/>
  <arg name="duration" default="$(eval 900 if mode == 'identify' else 300)"
       doc="flight length [sim s]; the launch exits after it (mode identify: an upper bound, 900 by default; the flight lands and ends once ident/status is done or aborted)"/>
  <arg name="land_at" default="$(eval float(arg('duration')) - 12.0)" doc="start:=floor: land at this sim time [s]"/>
  <arg name="seed" default="1" doc="seed of every random source"/>
  <arg name="push_at" default="-1" doc="sim time of a 1 m/s horizontal push [s]; negative = none"/>
  <arg name="estimate_time_offset" default="$(eval mode == 'identify')" doc="the flow corrects its camera-IMU time offset online (docs/flow.md); on by default in mode identify, whose fast tilting needs it"/>
  <arg name="step_at" default="-1" doc="mode hover: sim time [s] of a step of the hold point by step_m along the start heading (step_overshoot_m, step_settling_s in metrics.json); negative = none"/>
  <arg name="step_m" default="1.0" doc="mode hover: the step [m], within [-5, 5]"/>
  <arg name="headless" default="true" doc="no display: rviz (if asked) runs under xvfb-run"/>
  <arg name="rviz" default="false" doc="start rviz"/>
  <arg name="results_dir" default="$(env HOME)/.ros/uav_indoor_nav/results" doc="where metrics.json etc. go"/>
  <arg name="record" default="true"
       doc="record the flight to results_dir/flight.bag (in the manager, lz4; about 0.2 MB per sim s without images; replay with rosbag play --clock)"/>
  <arg name="record_images" default="false" doc="also record camera/image_raw (about 9 MB per sim s)"/>
  <arg name="manager" default="uav_manager"/>
  <arg name="mavlink_loop" default="false"
       doc="fly through the MAVLink bridge: the simulator as a pymavlink autopilot (docs/mavlink.md)"/>
  <!-- Realism of the twin (docs/realism.md): real (default) | ideal; the airframe flown. -->
  <arg name="realism" default="real" doc="config/realism/NAME.yaml: real | ideal (the ideal twin of the first rounds)"/>
  <arg name="vehicle" default="$(eval 'paper' if realism == 'ideal' else 'airframe_a')" doc="config/vehicles/NAME.yaml (default airframe_a; paper with realism:=ideal)"/>
  <arg name="laser_odom" default="true" doc="run the laser scan-matching odometry and fuse it (bias filter: position, heading, laser/flow height, baro offset; docs/laser_odometry.md). false: flow and baro alone, the paper's sensors (on the realistic twin the velocity scale then rides on the barometer: drift about 10 %)"/>
  <arg name="laser_mount_rotation" default="false" doc="laser odometry: turn the points by TF's mount rotation (the twin's TF carries its calibration error, which then acts; docs/laser_odometry.md)"/>
  <arg name="laser_profile_step_m" default="0" doc="laser odometry: the cost-profile step that widens a match's covariance where its points slide (0: the Hessian alone; docs/laser_odometry.md)"/>
  <arg name="laser_max_normal_angle_deg" default="45" doc="laser odometry: associate a scan point only with keyframe points whose line normal is within this of its own (180: any; docs/laser_odometry.md) [deg]"/>
  <arg name="laser_height" default="none" doc="none | mirror: a mirror deflects the first 12 beams of the scan to the floor; MirrorHeightNodelet gives range/down (a height, fused by the bias filter) and scan_planar for the planner and the laser odometry (config/laser_mirror.yaml, docs/laser_odometry.md)"/>
  <arg name="range" default="none" doc="downward rangefinder simulated on range/down and fused as a height (bias filter): none | tof (4 m, 1 cm, 10 Hz)"/>
  <arg name="flow_climb" default="true" doc="estimator: fuse the flow's climb rate (the floor's expansion); the baro offset estimated from the start"/>
  <arg name="floor" default="true" doc="estimator: the estimate never reads below the body's height standing on the floor (the twin's 0.1 m)"/>
  <arg name="climb_max_rate" default="1.0" doc="[m/s] estimator: the flow climb rate is not used beyond this climb or descent rate"/>
  <arg name="baro_offset_tau" default="8.0" doc="[s] estimator: the baro offset's correlation time (Gauss-Markov); 0: a random walk"/>
  <arg name="laser_jump_window" default="0.25" doc="[s] estimator: a laser chain's slide within this time is a jump, never forced (0: the previous position only; docs/laser_odometry.md)"/>
  <arg name="filter" default="bias" doc="estimator: bias (with the laser when laser_odom) | paper (the paper's KF, eq. 14)"/>
  <arg name="controller_gains" default="" doc="controller gains YAML (f1..f5, from the identify tool); empty: the paper's Table I"/>
  <!-- mode:=identify (launch/identify.launch, config/identify.yaml); empty: the config's value. -->
  <arg name="ident_config" default="$(find uav_indoor_nav)/config/identify.yaml" doc="identification session YAML"/>
  <arg name="ident_channels" default="" doc="channels flown in order, e.g. &quot;lat lon col ped&quot;"/>
  <arg name="ident_sweep_s" default="" doc="sweep duration of every channel [s]"/>
  <arg name="ident_prbs_s" default="" doc="PRBS duration of every channel [s]"/>
  <arg name="ident_amplitude" default="" doc="excitation amplitude of every channel [stick]"/>
  <arg name="ident_box_m" default="" doc="horizontal half size of the excursion box [m]"/>
  <arg name="ident_land_delay_s" default="10" doc="mode identify: land this long after the session is done or aborted [sim s]"/>
  <arg name="exit_when_done" default="true"
       doc="the metrics node is required: the launch ends with it (false: keep running, for rostests)"/>

  <arg if="$(eval state_source == 'truth')" name="state_topic" value="ground_truth/odom"/>
  <arg if="$(eval state_source == 'estimate')" name="state_topic" value="odom"/>

  <!-- Start height: standing on the floor (the body centre 0.1 m up on its legs) or hovering. -->
  <arg name="start_height" value="$(eval 0.1 if start == 'floor' else float(arg('height')))"/>
  <param name="use_sim_time" value="true"/>

  <include file="$(find uav_indoor_nav)/launch/manager.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>

  <!-- mavlink_loop: the simulator's IMU, baro and stick input go through sim/..., a pymavlink
       autopilot shim and the MAVLink bridge (UDP on 127.0.0.1) instead of straight to the stack. -->
  <arg name="sim_prefix" value="$(eval 'sim/' if mavlink_loop else '')"/>
  <group>
    <remap from="imu/data" to="$(arg sim_prefix)imu/data"/>
    <remap from="baro/pressure" to="$(arg sim_prefix)baro/pressure"/>
    <remap from="control/input" to="$(arg sim_prefix)control/input"/>
    <include file="$(find uav_indoor_nav)/launch/simulator.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="world" value="$(arg world)"/>
      <arg name="floor_texture" value="$(arg floor_texture)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="push_at" value="$(arg push_at)"/>
      <arg name="realism" value="$(arg realism)"/>
      <arg name="vehicle" value="$(arg vehicle)"/>
      <arg name="flight_height" value="$(arg start_height)"/>
      <arg name="faults" value="$(arg faults)"/>
      <arg name="range" value="$(arg range)"/>
      <arg name="laser_height" value="$(arg laser_height)"/>
      <!-- Start stepping once every lock-stepped nodelet, the metrics node and the recorder are up. -->
      <arg name="start_after_publishers" value="$(eval '[control/input, controller/input, flow/status, odom, reference, planner/reference, flight/state, metrics/progress'
           + (', controller/input_raw, ident/status' if mode == 'identify' else '')
           + (', laser_odom/status' if arg('laser_odom') else '')
           + (', /record/bag]' if arg('record') else ']'))"/>
      <!-- Stop stepping a little after the metrics node ends the flight (exit_when_done:=false). -->
      <arg name="duration" value="$(eval float(arg('duration')) + 2.0)"/>
    </include>
  </group>
  <group if="$(arg mavlink_loop)">
    <include file="$(find uav_indoor_nav)/launch/mavlink.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="url" value="udp://127.0.0.1:24541"/>
    </include>
    <node pkg="uav_indoor_nav" type="sim_autopilot_shim.py" name="sim_autopilot_shim" output="screen"
          launch-prefix="$(find uav_indoor_nav)/../../venv/bin/python">
      <param name="bridge_port" value="24541"/>
    </node>
  </group>

  <!-- Flow and estimator run and are scored whatever state_source is; the planner and the
       controller are fed state_topic. mode:=hover makes the planner hold position. -->
  <include file="$(find uav_indoor_nav)/launch/flow.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="baro_initial_height_m" value="$(arg start_height)"/>
    <arg name="estimate_time_offset" value="$(arg estimate_time_offset)"/>
  </include>
  <include file="$(find uav_indoor_nav)/launch/estimator.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="initial_height" value="$(arg start_height)"/>
    <arg name="filter" value="$(arg filter)"/>
    <arg name="use_laser" value="$(arg laser_odom)"/>
    <arg name="flow_climb" value="$(arg flow_climb)"/>
    <arg name="baro_offset_tau" value="$(arg baro_offset_tau)"/>
    <arg name="climb_max_rate" value="$(arg climb_max_rate)"/>
    <arg name="use_floor" value="$(arg floor)"/>
    <arg name="floor_height" value="0.1"/>
    <arg name="laser_jump_window" value="$(arg laser_jump_window)"/>
  </include>
  <include if="$(eval laser_height == 'mirror')" file="$(find uav_indoor_nav)/launch/mirror_height.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include if="$(arg laser_odom)" file="$(find uav_indoor_nav)/launch/laser_odom.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="scan_topic" value="$(eval 'scan_planar' if laser_height == 'mirror' else 'scan')"/>
    <!-- The realistic twin casts each scan from the tilted scan plane (sensors.cpp scan3d): level
         it with the IMU and drop the floor it sees; the ideal twin's scans are planar. -->
    <arg name="level_scan" value="$(eval realism != 'ideal')"/>
    <arg name="profile_step_m" value="$(arg laser_profile_step_m)"/>
    <arg name="use_mount_rotation" value="$(arg laser_mount_rotation)"/>
    <arg name="max_normal_angle_deg" value="$(arg laser_max_normal_angle_deg)"/>
  </include>
  <!-- Planner and controller talk through the flight manager (planner/reference -> reference,
       controller/input -> control/input). -->
  <group>
    <remap from="reference" to="planner/reference"/>
    <include file="$(find uav_indoor_nav)/launch/planner.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="state" value="$(arg state_topic)"/>
      <arg name="mode" value="$(eval 'hover' if mode == 'identify' else mode)"/>
      <arg name="side" value="$(arg side)"/>
      <arg name="literal" value="$(arg literal)"/>
      <arg name="scan_topic" value="$(eval 'scan_planar' if laser_height == 'mirror' else 'scan')"/>
      <arg name="height" value="$(arg height)"/>
      <arg name="step_at" value="$(arg step_at)"/>
      <arg name="step_m" value="$(arg step_m)"/>
    </include>
  </group>

  <!-- mode identify: controller -> controller/input_raw -> IdentifyNodelet (+ excitation) -> controller/input. -->
  <group>
    <remap from="control/input" to="$(eval 'controller/input_raw' if mode == 'identify' else 'controller/input')"/>
    <include file="$(find uav_indoor_nav)/launch/controller.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="state" value="$(arg state_topic)"/>
      <arg name="controller_gains" value="$(arg controller_gains)"/>
    </include>
  </group>
  <!-- The box, tilt and steadiness are judged on the onboard estimate (odom), as on a vehicle. -->
  <include if="$(eval mode == 'identify')" file="$(find uav_indoor_nav)/launch/identify.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg ident_config)"/>
    <arg name="state" value="odom"/>
    <arg name="ident_channels" value="$(arg ident_channels)"/>
    <arg name="ident_sweep_s" value="$(arg ident_sweep_s)"/>
    <arg name="ident_prbs_s" value="$(arg ident_prbs_s)"/>
    <arg name="ident_amplitude" value="$(arg ident_amplitude)"/>
    <arg name="ident_box_m" value="$(arg ident_box_m)"/>
  </include>

  <!-- Flight manager: start:=floor arms at takeoff_at, climbs to `height`, starts the mission and
       lands at land_at; start:=air begins hovering in mission. -->
  <include file="$(find uav_indoor_nav)/launch/flight_manager.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="state" value="$(arg state_topic)"/>
    <arg name="ground_height" value="$(eval arg('start_height') if start == 'floor' else 0.0)"/>
    <arg name="flight_height" value="$(arg height)"/>
    <arg name="start_airborne" value="$(eval start == 'air')"/>
    <arg name="auto_takeoff_at" value="$(eval arg('takeoff_at') if start == 'floor' else -1)"/>
    <arg name="auto_mission" value="true"/>
    <arg name="auto_land_at" value="$(eval arg('land_at') if start == 'floor' else -1)"/>
  </include>

  <node pkg="uav_indoor_nav" type="metrics_node.py" name="metrics" output="screen" required="$(arg exit_when_done)">
    <!-- It reads sim time from the ground-truth stamps; the 1 kHz /clock would only load it. -->
    <remap from="/clock" to="/metrics/unused_clock"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="results_dir" value="$(arg results_dir)"/>
    <param name="world" value="$(arg world)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="state_source" value="$(arg state_source)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="push_at" value="$(arg push_at)"/>
    <param name="step_at" value="$(arg step_at)"/>
    <param name="step_m" value="$(arg step_m)"/>
    <param name="start" value="$(arg start)"/>
    <param name="faults" value="$(arg faults)"/>
    <param name="flight_height" value="$(arg height)"/>
    <param name="ground_height" value="0.1"/>
    <param name="side" value="$(arg side)"/>
    <param name="literal" value="$(arg literal)"/>
    <param name="ident_land_delay_s" value="$(arg ident_land_delay_s)"/>
  </node>

  <!-- Absolute names: the bag stores topic names as given, and replay.launch plays /name.
       Recorded in the manager (record.launch): rosbag record, out of process, drops messages
       when the simulator outruns it on a loaded machine. -->
  <arg name="record_image_topic" value="$(eval '/camera/image_raw' if record_images else '')"/>
  <arg name="record_ident_topics" value="$(eval '/controller/input_raw /ident/excitation /ident/status' if mode == 'identify' else '')"/>
  <include if="$(arg record)" file="$(find uav_indoor_nav)/launch/record.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="path" value="$(arg results_dir)/flight.bag"/>
    <arg name="topics" value="/tf /tf_static /imu/data /baro/pressure /scan /camera/camera_info /ground_truth/odom
         /ground_truth/clearance /odom /flow/twist /flow/status /reference /control/input /planner/markers /planner/reference /planner/status /controller/input /flight/state /laser_odom/odom /laser_odom/status /range/down
         $(arg record_ident_topics) $(arg record_image_topic)"/>
    <arg name="latched" value="$(eval '/tf_static /map /ident/status' if mode == 'identify' else '/tf_static /map')"/>
  </include>

  <!-- The offboard camera stream (offboard/camera/image; lazy: idle while nobody watches). -->
  <include file="$(find uav_indoor_nav)/launch/offboard_stream.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>

  <group if="$(arg rviz)">
    <node pkg="rviz" type="rviz" name="rviz" output="log" args="-d $(find uav_indoor_nav)/config/uav_indoor_nav.rviz"
          launch-prefix="$(eval 'xvfb-run -a -s \'-screen 0 1280x1024x24\'' if headless else '')"/>
  </group>
</launch>
