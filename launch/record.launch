<!-- Loads BagRecorderNodelet into the manager: records `topics` to `path` from inside the
     manager, intra-process and with unbounded queues, so that a simulator stepping faster than
     real time loses nothing to the recorder (rosbag record, out of process, drops under load).
     The bag is <path>.active while recording and <path> once the manager shuts down. -->
<launch>
  <arg name="manager" default="uav_manager" doc="name of the nodelet manager to join"/>
  <arg name="path" doc="bag file to write (absolute; its folder is created)"/>
  <arg name="topics" doc="names to record, separated by spaces"/>
  <arg name="compression" default="lz4" doc="none | lz4 | bz2"/>
  <arg name="latched" default="/tf_static /map" doc="topics written as latched (rosbag play re-latches them)"/>
  <arg name="name" default="record"/>
  <node pkg="nodelet" type="nodelet" name="$(arg name)" args="load uav_indoor_nav/BagRecorderNodelet $(arg manager) --no-bond"
        output="screen">
    <param name="path" value="$(arg path)"/>
    <param name="topics" value="$(arg topics)"/>
    <param name="compression" value="$(arg compression)"/>
    <param name="latched" value="$(arg latched)"/>
  </node>
</launch>
