<!-- A simulated flight with non-default sensor mountings (simulator ~camera_mount, ~laser_mount,
     published on /tf_static and recorded), images recorded for the replay: test/system/replay_mounts.test. -->
<launch>
  <arg name="duration"/>
  <arg name="results_dir"/>
  <!-- Camera 5 cm ahead of the centre, image x towards the nose (the default: to the right);
       laser 5 cm ahead, 12 cm up, turned 0.3 rad to the left. -->
  <rosparam param="/simulator/camera_mount">[0.05, 0.0, 0.0, 3.14159265, 0.0, 0.0]</rosparam>
  <rosparam param="/simulator/laser_mount">[0.05, 0.0, 0.12, 0.0, 0.0, 0.3]</rosparam>
  <include file="$(find uav_indoor_nav)/launch/sim.launch">
    <arg name="start" value="air"/>  <!-- hovering from t = 0 (no take-off) -->
    <arg name="duration" value="$(arg duration)"/>
    <arg name="results_dir" value="$(arg results_dir)"/>
    <arg name="record" value="true"/>
    <arg name="record_images" value="true"/>
    <arg name="seed" value="3"/>
    <!-- Ideal twin: the checker compares the bag's /tf_static with the mountings above to 1e-6;
         realism:=real's calibration part gives the onboard side mountings ~1 deg / 1 cm off the
         true ones on purpose (docs/realism.md). -->
    <arg name="realism" value="ideal"/>
    <!-- Flow and baro alone, here and in the replay: replayed through the laser odometry (not in
         the lockstep there) the estimate differs from the live one by 0.050 m at most (two CI runs
         of round 3 session 10: 0.0498, 0.0501 m), at this test's 0.05 m tolerance, which is
         about the mountings, not the laser. -->
    <arg name="laser_odom" value="false"/>
  </include>
</launch>
