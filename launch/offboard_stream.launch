<!-- Onboard side of the offboard (laptop) view: the camera throttled and downscaled for a Wi-Fi
     link, as offboard/camera/image (ImageThrottleNodelet in the onboard manager). Lazy: it reads
     the camera and sends only while someone subscribes. Everything else rviz shows (scan, odom,
     /tf, /tf_static, planner/markers, map) is the onboard topics themselves. onboard.launch and
     sim.launch include this; nothing onboard subscribes to anything the offboard side sends. -->
<launch>
  <arg name="manager" default="uav_manager"/>
  <arg name="image_topic" default="camera/image_raw" doc="the full camera stream onboard"/>
  <arg name="max_rate_hz" default="5.0" doc="offboard image rate [Hz of image stamps]"/>
  <arg name="downscale" default="4" doc="width and height divided by this (640x480 -> 160x120)"/>
  <node pkg="nodelet" type="nodelet" name="offboard_image" args="load uav_indoor_nav/ImageThrottleNodelet $(arg manager) --no-bond">
    <remap from="camera/image_raw" to="$(arg image_topic)"/>
    <param name="max_rate_hz" value="$(arg max_rate_hz)"/>
    <param name="downscale" value="$(arg downscale)"/>
  </node>
</launch>
