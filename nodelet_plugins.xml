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

  <!-- simulator -->
  <library path="lib/libuav_simulator_nodelet">
    <class name="uav_indoor_nav/SimulatorNodelet" type="uav_indoor_nav::SimulatorNodelet" base_class_type="nodelet::Nodelet">
      <description>MRPT hall simulator: identified quadrotor model at 1 ms on /clock, laser, camera, IMU, baro, ground truth; lock-stepped.</description>
    </class>
  </library>

  <!-- flow -->

  <!-- estimator -->

  <!-- planner -->
  <library path="lib/libuav_planner_nodelet">
    <class name="uav_indoor_nav/WallFollowNodelet" type="uav_indoor_nav::WallFollowNodelet" base_class_type="nodelet::Nodelet">
      <description>Wall following (paper V): APF eq. 15-17 on the scan, PCL RANSAC wall line, heading law; one reference per scan.</description>
    </class>
  </library>

  <!-- system -->

</class_libraries>
