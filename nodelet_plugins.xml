<!-- Every nodelet of uav_indoor_nav; each library is built by its area (src/<area>/area.cmake). -->
<class_libraries>

  <!-- controller -->
  <library path="lib/libuav_controller_nodelet">
    <class name="uav_indoor_nav/ControllerNodelet" type="uav_indoor_nav::ControllerNodelet"
           base_class_type="nodelet::Nodelet">
      <description>Outer-loop controller (Table I gains, feed-forward through the design models):
        odom + reference -> control/input, one per state message.</description>
    </class>
  </library>

  <!-- ident -->
  <library path="lib/libuav_ident_nodelet">
    <class name="uav_indoor_nav/IdentifyNodelet" type="uav_indoor_nav::IdentifyNodelet" base_class_type="nodelet::Nodelet">
      <description>Identification flight (issue 14): from a steady hover, a frequency sweep and a PRBS added to one stick
        channel at a time (controller/input_raw + excitation -> controller/input), within an excursion box and a tilt
        limit; ident/excitation, ident/status (latched).</description>
    </class>
  </library>

  <!-- simulator -->
  <library path="lib/libuav_simulator_nodelet">
    <class name="uav_indoor_nav/SimulatorNodelet" type="uav_indoor_nav::SimulatorNodelet" base_class_type="nodelet::Nodelet">
      <description>MRPT hall simulator: identified quadrotor model at 1 ms on /clock, laser, camera, IMU, baro, ground truth; lock-stepped.</description>
    </class>
  </library>

  <!-- flow -->
  <library path="lib/libuav_flow_nodelet">
    <class name="uav_indoor_nav/FlowNodelet" type="uav_indoor_nav::FlowNodelet" base_class_type="nodelet::Nodelet">
      <description>Optical-flow body velocity from the downward camera (paper IV-A): flow/twist, flow/status.</description>
    </class>
  </library>

  <!-- estimator -->
  <library path="lib/libuav_estimator_nodelet">
    <class name="uav_indoor_nav/EstimatorNodelet" type="uav_indoor_nav::EstimatorNodelet" base_class_type="nodelet::Nodelet">
      <description>State estimator: barometer height (eq. 13) and the 50 Hz Kalman filter (eq. 14, or with an
        accelerometer-bias state) fusing imu/data, baro/pressure and flow/twist into odom and TF odom to base_link.</description>
    </class>
  </library>

  <!-- laser_odom -->
  <library path="lib/libuav_laser_odom_nodelet">
    <class name="uav_indoor_nav/LaserOdomNodelet" type="uav_indoor_nav::LaserOdomNodelet" base_class_type="nodelet::Nodelet">
      <description>Laser scan-matching odometry (point-to-line ICP against keyframes, IMU de-skew): laser_odom/odom, laser_odom/status.</description>
    </class>
    <class name="uav_indoor_nav/MirrorHeightNodelet" type="uav_indoor_nav::MirrorHeightNodelet" base_class_type="nodelet::Nodelet">
      <description>Height from the laser's height mirror (beams deflected to the floor): range/down, and scan_planar without those beams.</description>
    </class>
  </library>

  <!-- planner -->
  <library path="lib/libuav_planner_nodelet">
    <class name="uav_indoor_nav/WallFollowNodelet" type="uav_indoor_nav::WallFollowNodelet" base_class_type="nodelet::Nodelet">
      <description>Wall following (paper V): APF eq. 15-17 on the scan, PCL RANSAC wall line, heading law; one reference per scan.</description>
    </class>
  </library>

  <!-- system -->
  <library path="lib/libuav_system_nodelet">
    <class name="uav_indoor_nav/BagRecorderNodelet" type="uav_indoor_nav::BagRecorderNodelet" base_class_type="nodelet::Nodelet">
      <description>Records topics to a bag from inside the manager, intra-process with unbounded queues: nothing is
        dropped however fast the simulator steps (rosbag record's 100-message queues drop under load).</description>
    </class>
    <class name="uav_indoor_nav/MountsNodelet" type="uav_indoor_nav::MountsNodelet" base_class_type="nodelet::Nodelet">
      <description>Static TFs base_link -> laser and base_link -> camera_optical from parameters (real vehicles).</description>
    </class>
    <class name="uav_indoor_nav/ZeroCopyCheckNodelet" type="uav_indoor_nav::ZeroCopyCheckNodelet" base_class_type="nodelet::Nodelet">
      <description>Publishes, from inside the manager, how many received messages were the very published buffers.</description>
    </class>
    <class name="uav_indoor_nav/ImageThrottleNodelet" type="uav_indoor_nav::ImageThrottleNodelet" base_class_type="nodelet::Nodelet">
      <description>The offboard camera stream: camera/image_raw at a lower rate and resolution on offboard/camera/image,
        subscribed to the camera only while someone watches.</description>
    </class>
  </library>

  <!-- mavlink -->
  <library path="lib/libuav_mavlink_nodelet">
    <class name="uav_indoor_nav/MavlinkNodelet" type="uav_indoor_nav::MavlinkNodelet" base_class_type="nodelet::Nodelet">
      <description>MAVLink 2 bridge to a PX4 / ArduPilot flight controller (serial or UDP): attitude, IMU, pressure -> imu/data,
        baro/pressure in onboard time (TIMESYNC); control/input -> MANUAL_CONTROL or RC_CHANNELS_OVERRIDE; heartbeat watch -> failsafe/request.</description>
    </class>
  </library>

  <!-- flight -->
  <library path="lib/libuav_flight_nodelet">
    <class name="uav_indoor_nav/FlightManagerNodelet" type="uav_indoor_nav::FlightManagerNodelet" base_class_type="nodelet::Nodelet">
      <description>Flight manager: arming, take-off, landing, health checks and failsafes; planner/reference -> reference,
        controller/input -> control/input; flight/state (latched), /diagnostics, flight/* services.</description>
    </class>
  </library>

</class_libraries>
