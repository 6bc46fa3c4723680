<!-- MAVLink bridge to a PX4 / ArduPilot flight controller (docs/mavlink.md): loads
     uav_indoor_nav/MavlinkNodelet into the manager. Publishes imu/data, baro/pressure (onboard
     time), mavlink/link_ok, mavlink/armed, failsafe/request, /diagnostics; subscribes
     control/input (-> MANUAL_CONTROL or RC_CHANNELS_OVERRIDE) and, if send_odometry, odom. -->
<launch>
  <arg name="manager" default="uav_manager" doc="nodelet manager to load into"/>
  <arg name="url" default="udp://:14540" doc="serial:///dev/ttyACM0:921600 | udp://[host]:port[@host:port]"/>
  <arg name="stick_output" default="manual_control" doc="manual_control (PX4) | rc_override (ArduPilot)"/>
  <arg name="target_system_id" default="0" doc="autopilot's MAVLink system id (0: the first heard)"/>
  <arg name="system_id" default="1" doc="this computer's MAVLink system id"/>
  <arg name="heartbeat_timeout_s" default="2.0" doc="autopilot heartbeat older than this: link lost, failsafe requested"/>
  <arg name="send_odometry" default="false" doc="send odom to the autopilot as ODOMETRY"/>
  <node pkg="nodelet" type="nodelet" name="mavlink" output="screen"
        args="load uav_indoor_nav/MavlinkNodelet $(arg manager) --no-bond">
    <param name="url" value="$(arg url)"/>
    <param name="stick_output" value="$(arg stick_output)"/>
    <param name="target_system_id" value="$(arg target_system_id)"/>
    <param name="system_id" value="$(arg system_id)"/>
    <param name="heartbeat_timeout_s" value="$(arg heartbeat_timeout_s)"/>
    <param name="send_odometry" value="$(arg send_odometry)"/>
  </node>
</launch>
