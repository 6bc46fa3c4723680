<!-- FlightManagerNodelet in the given nodelet manager: arming, take-off, landing, failsafes.
     It sits between the planner and the controller (planner/reference -> reference) and between
     the controller and the vehicle (controller/input -> control/input); remap the planner's
     output to planner/reference and the controller's to controller/input (sim.launch and
     onboard.launch do). Services flight/{arm,takeoff,mission_start,mission_stop,land,disarm}
     (std_srvs/Trigger) and flight/command (uav_indoor_nav/FlightCommand); state on flight/state. -->
<launch>
  <arg name="manager" default="uav_manager" doc="nodelet manager to load into"/>
  <arg name="state" default="odom" doc="state the controller flies on: odom | ground_truth/odom"/>
  <arg name="flight_height" default="1.5" doc="take-off target [m]"/>
  <arg name="ground_height" default="0.0" doc="estimated height standing on the floor [m]"/>
  <arg name="start_airborne" default="false" doc="true: the flight begins hovering (no take-off)"/>
  <arg name="auto_takeoff_at" default="-1" doc="arm and take off at this time [s]; negative: wait for flight/arm, flight/takeoff"/>
  <arg name="auto_mission" default="false" doc="start the mission once hovering"/>
  <arg name="auto_land_at" default="-1" doc="land at this time [s]; negative: wait for flight/land"/>
  <node pkg="nodelet" type="nodelet" name="flight_manager" output="screen"
        args="load uav_indoor_nav/FlightManagerNodelet $(arg manager) --no-bond">
    <remap from="state" to="$(arg state)"/>
    <param name="flight_height_m" value="$(arg flight_height)"/>
    <param name="ground_height_m" value="$(arg ground_height)"/>
    <param name="start_airborne" value="$(arg start_airborne)"/>
    <param name="auto_takeoff_at_s" value="$(arg auto_takeoff_at)"/>
    <param name="auto_mission" value="$(arg auto_mission)"/>
    <param name="auto_land_at_s" value="$(arg auto_land_at)"/>
  </node>
</launch>
