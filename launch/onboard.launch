<!-- The onboard stack for the vehicle's own computer, without the simulator: flow, estimator,
     wall follower and controller in one nodelet manager, plus the sensor mountings (TF).
     Point the *_topic args at your drivers' topics, e.g.
       roslaunch uav_indoor_nav onboard.launch imu_topic:=/sbg/imu scan_topic:=/hokuyo/scan
     Inputs: imu (sensor_msgs/Imu: orientation + linear_acceleration, FLU, orientation in a
     gravity-aligned ENU frame), barometer (sensor_msgs/FluidPressure, Pa), downward camera
     (sensor_msgs/Image + CameraInfo), laser (sensor_msgs/LaserScan). Output: control/input
     (uav_indoor_nav/ControlInput) for the vehicle's stick-command interface (idle sticks,
     collective -1, while disarmed; manual/input overrides while fresh); odom + TF; flight/state.
     With a PX4 / ArduPilot flight controller, let the MAVLink bridge be that interface and the
     AHRS + barometer (docs/mavlink.md):
       roslaunch uav_indoor_nav onboard.launch autopilot:=mavlink url:=serial:///dev/ttyACM0:921600 -->
<launch>
  <arg name="manager" default="uav_manager"/>
  <arg name="imu_topic" default="imu/data"/>
  <arg name="baro_topic" default="baro/pressure"/>
  <arg name="image_topic" default="camera/image_raw"/>
  <arg name="camera_info_topic" default="camera/camera_info"/>
  <arg name="scan_topic" default="scan"/>
  <arg name="control_topic" default="control/input"/>
  <arg name="autopilot" default="none" doc="none (your drivers on the *_topic args) | mavlink"/>
  <arg name="url" default="udp://:14540" doc="mavlink: serial:///dev/ttyACM0:921600 or udp://:14540"/>
  <arg name="stick_output" default="manual_control" doc="mavlink: manual_control (PX4) | rc_override (ArduPilot)"/>
  <arg name="mode" default="wall_follow"
       doc="wall_follow | hover | identify (identification flight from a hover in mission; the pilot lands when ident/status says done or aborted; docs/identify.md)"/>
  <arg name="estimate_time_offset" default="$(eval mode == 'identify')" doc="the flow corrects its camera-IMU time offset online (docs/flow.md); on by default in mode identify, whose fast tilting needs it"/>
  <arg name="controller_gains" default="" doc="controller gains YAML (f1..f5, from the identify tool); empty: the paper's Table I"/>
  <arg name="ident_config" default="$(find uav_indoor_nav)/config/identify.yaml" doc="mode identify: session YAML"/>
  <arg name="ident_channels" default="" doc="mode identify: channels in order; empty: the config's"/>
  <arg name="ident_sweep_s" default="" doc="mode identify: sweep duration of every channel [s]; empty: the config's"/>
  <arg name="ident_prbs_s" default="" doc="mode identify: PRBS duration of every channel [s]; empty: the config's"/>
  <arg name="ident_amplitude" default="" doc="mode identify: excitation amplitude of every channel; empty: the config's"/>
  <arg name="ident_box_m" default="" doc="mode identify: horizontal half size of the excursion box [m]; empty: the config's"/>
  <arg name="side" default="left" doc="left | right"/>
  <arg name="height" default="1.5" doc="flight height [m]"/>
  <arg name="initial_height" default="0.0" doc="height when the estimator starts [m] (0: on the ground)"/>
  <arg name="floor" default="true" doc="the estimate never reads below floor_height, the take-off floor (docs/height.md); false for a flight below it (a stairwell)"/>
  <arg name="floor_height" default="$(arg initial_height)" doc="[m] the body's height standing on the floor"/>
  <arg name="flow_climb" default="true" doc="the estimator fuses the flow's climb rate (docs/height.md)"/>
  <arg name="laser_odom" default="true" doc="run the laser scan-matching odometry and fuse it (docs/laser_odometry.md). Where no wall is in range it falls back to flow and baro (docs/laser_odometry.md, fallbacks); false: flow and baro alone"/>
  <arg name="laser_mount_rotation" default="false" doc="laser odometry: turn the points by TF's mount rotation (base_link &lt;- laser): set true when the laser is mounted yawed, tilted or upside down (docs/laser_odometry.md)"/>
  <arg name="laser_height" default="none" doc="none | mirror: your laser has a height mirror (config/laser_mirror.yaml: measure its beams, angle and distance): range/down from it, the planner and the laser odometry on scan_planar"/>
  <arg name="mirror_file" default="$(find uav_indoor_nav)/config/laser_mirror.yaml"/>
  <arg name="mount_sensors" default="true" doc="publish base_link -> laser / camera_optical (set false if your URDF does)"/>
  <arg name="laser_mount" default="[0.0, 0.0, 0.10, 0.0, 0.0, 0.0]" doc="[x, y, z, roll, pitch, yaw] m, rad in base_link"/>
  <arg name="camera_mount" default="[0.0, 0.0, 0.0, 3.14159265, 0.0, -1.57079633]" doc="optical frame, looking down"/>

  <include file="$(find uav_indoor_nav)/launch/manager.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>

  <group>
    <remap from="imu/data" to="$(arg imu_topic)"/>
    <remap from="baro/pressure" to="$(arg baro_topic)"/>
    <remap from="camera/image_raw" to="$(arg image_topic)"/>
    <remap from="camera/camera_info" to="$(arg camera_info_topic)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
    <remap from="control/input" to="$(arg control_topic)"/>
    <!-- autopilot:=mavlink: the bridge publishes imu/data and baro/pressure and takes control/input
         (inside the remaps, so the estimator and controller meet it on the same topics). -->
    <include if="$(eval autopilot == 'mavlink')" file="$(find uav_indoor_nav)/launch/mavlink.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="url" value="$(arg url)"/>
      <arg name="stick_output" value="$(arg stick_output)"/>
    </include>
    <include file="$(find uav_indoor_nav)/launch/flow.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="baro_initial_height_m" value="$(arg initial_height)"/>
      <arg name="estimate_time_offset" value="$(arg estimate_time_offset)"/>
    </include>
    <include file="$(find uav_indoor_nav)/launch/estimator.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="initial_height" value="$(arg initial_height)"/>
      <arg name="use_laser" value="$(arg laser_odom)"/>
      <arg name="use_floor" value="$(arg floor)"/>
      <arg name="floor_height" value="$(arg floor_height)"/>
      <arg name="flow_climb" value="$(arg flow_climb)"/>
    </include>
    <include if="$(eval laser_height == 'mirror')" file="$(find uav_indoor_nav)/launch/mirror_height.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="mirror_file" value="$(arg mirror_file)"/>
    </include>
    <include if="$(arg laser_odom)" file="$(find uav_indoor_nav)/launch/laser_odom.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="scan_topic" value="$(eval 'scan_planar' if laser_height == 'mirror' else 'scan')"/>
      <arg name="use_mount_rotation" value="$(arg laser_mount_rotation)"/>
    </include>
    <!-- Planner and controller talk through the flight manager: it owns arming, take-off,
         landing and failsafes (call flight/arm, flight/takeoff, flight/mission_start,
         flight/land, flight/disarm; watch flight/state). Nothing moves until armed. -->
    <group>
      <remap from="reference" to="planner/reference"/>
      <include file="$(find uav_indoor_nav)/launch/planner.launch">
        <arg name="manager" value="$(arg manager)"/>
        <arg name="mode" value="$(eval 'hover' if mode == 'identify' else mode)"/>
        <arg name="side" value="$(arg side)"/>
        <arg name="height" value="$(arg height)"/>
        <arg name="scan_topic" value="$(eval 'scan_planar' if laser_height == 'mirror' else scan_topic)"/>
      </include>
    </group>
    <group>
      <remap from="control/input" to="$(eval 'controller/input_raw' if mode == 'identify' else 'controller/input')"/>
      <include file="$(find uav_indoor_nav)/launch/controller.launch">
        <arg name="manager" value="$(arg manager)"/>
        <arg name="controller_gains" value="$(arg controller_gains)"/>
      </include>
    </group>
    <!-- mode identify: controller/input_raw + excitation -> controller/input (record with record.launch:
         /control/input /controller/input /controller/input_raw /ident/excitation /ident/status /imu/data /odom
         /baro/pressure /tf /tf_static). -->
    <include if="$(eval mode == 'identify')" file="$(find uav_indoor_nav)/launch/identify.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="config" value="$(arg ident_config)"/>
      <arg name="ident_channels" value="$(arg ident_channels)"/>
      <arg name="ident_sweep_s" value="$(arg ident_sweep_s)"/>
      <arg name="ident_prbs_s" value="$(arg ident_prbs_s)"/>
      <arg name="ident_amplitude" value="$(arg ident_amplitude)"/>
      <arg name="ident_box_m" value="$(arg ident_box_m)"/>
    </include>
    <include file="$(find uav_indoor_nav)/launch/flight_manager.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="flight_height" value="$(arg height)"/>
      <arg name="ground_height" value="$(arg initial_height)"/>
    </include>
  </group>

  <!-- The offboard camera stream for a laptop's rviz (offboard.launch); idle while nobody watches. -->
  <include file="$(find uav_indoor_nav)/launch/offboard_stream.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="image_topic" value="$(arg image_topic)"/>
  </include>

  <node if="$(arg mount_sensors)" pkg="nodelet" type="nodelet" name="mounts"
        args="load uav_indoor_nav/MountsNodelet $(arg manager) --no-bond">
    <rosparam param="laser_mount" subst_value="true">$(arg laser_mount)</rosparam>
    <rosparam param="camera_mount" subst_value="true">$(arg camera_mount)</rosparam>
  </node>
</launch>
