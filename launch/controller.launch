<!-- Outer-loop controller: loads uav_indoor_nav/ControllerNodelet into the manager.
     Subscribes the state (nav_msgs/Odometry) and reference; publishes control/input. -->
<launch>
  <arg name="manager" default="uav_manager" doc="nodelet manager to load into"/>
  <arg name="state" default="odom" doc="state topic: odom (estimate) or ground_truth/odom (truth)"/>
  <arg name="reference" default="reference" doc="reference topic (uav_indoor_nav/Reference)"/>
  <arg name="controller_gains" default="" doc="gains YAML (f1..f5, as ident::gainsYaml / the identify tool writes); empty: the paper's Table I"/>
  <node pkg="nodelet" type="nodelet" name="controller" output="screen"
        args="load uav_indoor_nav/ControllerNodelet $(arg manager) --no-bond">
    <remap from="odom" to="$(arg state)"/>
    <remap from="reference" to="$(arg reference)"/>
    <param name="gains_file" value="$(arg controller_gains)"/>
  </node>
</launch>
