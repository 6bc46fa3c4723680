<!-- Replays a recorded flight (rosbag play -clock) through the onboard flow and estimator
     (planner optional), in one nodelet manager, and writes the same metrics when the bag holds
     ground truth (a simulated flight). The bag's own estimate is played as live/odom for
     comparison; its /tf is not played (the replayed estimator publishes odom -> base_link), its
     /tf_static always is (the bag's own sensor mountings).
       roslaunch uav_indoor_nav replay.launch bag:=/path/flight.bag duration:=60 results_dir:=/tmp/replay
     flow:=true needs camera/image_raw in the bag (sim.launch record_images:=true); flow:=false
     fuses the bag's recorded flow/twist instead. -->
<launch>
  <arg name="bag" doc="the recorded flight (absolute path)"/>
  <arg name="duration" doc="sim seconds of the bag to score (from its start)"/>
  <arg name="results_dir" default="$(env HOME)/.ros/uav_indoor_nav/replay"/>
  <arg name="rate" default="1.0" doc="rosbag play rate"/>
  <arg name="flow" default="true" doc="true: run the flow on the bag's images; false: use the bag's flow/twist"/>
  <arg name="planner" default="false" doc="also run the wall follower on the bag's scans"/>
  <arg name="initial_height" default="1.5" doc="height at the bag's start [m] (estimator initial_height)"/>
  <arg name="floor" default="true" doc="the estimate never reads below floor_height (as sim.launch); false for a flight below its take-off floor"/>
  <arg name="floor_height" default="0.1" doc="[m] the body's height standing on the floor (the twin's 0.1)"/>
  <arg name="metrics" default="true" doc="score against the bag's ground_truth/odom"/>
  <arg name="record" default="true" doc="record the replayed estimate to results_dir/replay.bag"/>
  <arg name="manager" default="uav_manager"/>
  <arg name="rviz" default="false" doc="also start rviz (offboard.launch) and the offboard camera stream"/>
  <arg name="headless" default="false" doc="rviz under xvfb-run"/>
  <arg name="laser_odom" default="true" doc="run the laser odometry on the bag's scans (set as the live flight had it: on by default there too)"/>
  <arg name="level_scan" default="true" doc="laser odometry: level scans with the IMU and drop the floor they see (a real vehicle's bag, or the realistic twin's; false for a bag of the ideal twin, whose scans are planar)"/>

  <param name="use_sim_time" value="true"/>

  <include file="$(find uav_indoor_nav)/launch/manager.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include if="$(arg flow)" file="$(find uav_indoor_nav)/launch/flow.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include file="$(find uav_indoor_nav)/launch/estimator.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="initial_height" value="$(arg initial_height)"/>
    <arg name="use_floor" value="$(arg floor)"/>
    <arg name="floor_height" value="$(arg floor_height)"/>
    <!-- the onboard 0.3 s of wall time at the replay rate (a loaded machine delays a topic) -->
    <arg name="history" value="$(eval max(0.3, 0.3 * float(arg('rate'))))"/>
  </include>
  <include if="$(arg laser_odom)" file="$(find uav_indoor_nav)/launch/laser_odom.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="level_scan" value="$(arg level_scan)"/>
  </include>
  <include if="$(arg planner)" file="$(find uav_indoor_nav)/launch/planner.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>

  <!-- Only topics somebody here subscribes to: rosbag play waits for a subscriber on each.
       /tf_static whenever something here reads TF (flow, planner, metrics, rviz): the bag's own
       sensor mountings and map -> odom, not the defaults. -->
  <arg name="topics" value="$(eval '/imu/data /baro/pressure'
       + (' /tf_static' if arg('flow') or arg('planner') or arg('metrics') or arg('rviz') else '')
       + (' /camera/image_raw /camera/camera_info' if arg('flow') else ' /flow/twist /flow/status')
       + (' /scan' if arg('planner') or arg('laser_odom') else '')
       + (' /ground_truth/odom /ground_truth/clearance' if arg('metrics') else '')
       + (' /odom' if arg('record') else ''))"/>
  <node pkg="rosbag" type="play" name="play" output="log" required="$(eval not arg('metrics'))"
        args="--clock --rate $(arg rate) --wait-for-subscribers $(arg bag) --topics $(arg topics) /odom:=/live/odom"/>

  <node if="$(arg metrics)" pkg="uav_indoor_nav" type="metrics_node.py" name="metrics" output="screen" required="true">
    <param name="duration" value="$(arg duration)"/>
    <param name="results_dir" value="$(arg results_dir)"/>
    <param name="mode" value="replay"/>
    <param name="state_source" value="estimate"/>
    <param name="seed" value="-1"/>
  </node>

  <!-- rviz on this (offboard) machine: the replayed estimate, scan, markers, the camera stream. -->
  <group if="$(arg rviz)">
    <include file="$(find uav_indoor_nav)/launch/offboard_stream.launch">
      <arg name="manager" value="$(arg manager)"/>
    </include>
    <include file="$(find uav_indoor_nav)/launch/offboard.launch">
      <arg name="headless" value="$(arg headless)"/>
    </include>
  </group>

  <include if="$(arg record)" file="$(find uav_indoor_nav)/launch/record.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="path" value="$(arg results_dir)/replay.bag"/>
    <arg name="topics" value="/odom /live/odom /flow/twist /flow/status /ground_truth/odom"/>
  </include>
</launch>
