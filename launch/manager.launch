<!-- One nodelet manager that every nodelet of uav_indoor_nav joins (zero-copy between them). -->
<launch>
  <arg name="manager" default="uav_manager" doc="name of the nodelet manager"/>
  <arg name="num_worker_threads" default="4"/>
  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="$(arg num_worker_threads)"/>
  </node>
</launch>
