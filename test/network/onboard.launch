<!-- The vehicle side of the namespace test (test/network/netns_test.py runs it inside the
     onboard network namespace): the simulated flight (sim.launch, running on), the zero-copy
     report (to see whether the offboard image stream reads the camera) and the onboard monitor. -->
<launch>
  <arg name="results_dir"/>
  <arg name="seed" default="1"/>
  <include file="$(find uav_indoor_nav)/launch/sim.launch">
    <arg name="start" value="air"/>  <!-- hovering from t = 0 (no take-off) -->
    <arg name="duration" value="3000"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="record" value="false"/>
    <arg name="exit_when_done" value="false"/>
    <arg name="results_dir" value="$(arg results_dir)"/>
  </include>
  <node pkg="nodelet" type="nodelet" name="zero_copy_check" args="load uav_indoor_nav/ZeroCopyCheckNodelet uav_manager">
    <param name="period" value="0.5"/>
  </node>
  <node pkg="uav_indoor_nav" type="network_monitor.py" name="onboard_monitor" args="onboard $(arg results_dir)/onboard.json"
        output="screen" required="true"/>
</launch>
