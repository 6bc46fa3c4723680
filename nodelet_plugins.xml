<!-- Every nodelet of uav_indoor_nav; each library is built by its area (src/<area>/area.cmake). -->
<class_libraries>

  <!-- controller -->

  <!-- simulator -->

  <!-- flow -->
  <library path="lib/libuav_flow_nodelet">
    <class name="uav_indoor_nav/FlowNodelet" type="uav_indoor_nav::FlowNodelet" base_class_type="nodelet::Nodelet">
      <description>Optical-flow body velocity from the downward camera (paper IV-A): flow/twist, flow/status.</description>
    </class>
  </library>

  <!-- estimator -->

  <!-- planner -->

  <!-- system -->

</class_libraries>
