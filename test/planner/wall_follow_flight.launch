<!-- One wall-following flight on ground truth in the real simulator: sim.launch
     state_source:=truth mode:=wall_follow (it includes the planner). Used by
     wall_follow_truth.test and run_loops.sh. -->
<launch>
  <arg name="world" default="$(find uav_indoor_nav)/worlds/hall.yaml"/>
  <arg name="side" default="left"/>
  <arg name="duration" default="40"/>
  <arg name="results_dir" default="/tmp/uav_wall_follow"/>
  <arg name="exit_when_done" default="true"/>
  <include file="$(find uav_indoor_nav)/launch/sim.launch">
    <arg name="start" value="air"/>  <!-- hovering from t = 0 (no take-off) -->
    <arg name="world" value="$(arg world)"/>
    <arg name="mode" value="wall_follow"/>
    <arg name="side" value="$(arg side)"/>
    <arg name="state_source" value="truth"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="record" value="false"/>
    <arg name="results_dir" value="$(arg results_dir)"/>
    <arg name="exit_when_done" value="$(arg exit_when_done)"/>
  </include>
</launch>
