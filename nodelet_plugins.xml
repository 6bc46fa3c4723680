<!-- Every nodelet of uav_indoor_nav; each library is built by its area (src/<area>/area.cmake). -->
<class_libraries>

  <!-- controller -->

  <!-- simulator -->

  <!-- flow -->

  <!-- estimator -->

  <!-- planner -->
  <library path="lib/libuav_planner_nodelet">
    <class name="uav_indoor_nav/WallFollowNodelet" type="uav_indoor_nav::WallFollowNodelet" base_class_type="nodelet::Nodelet">
      <description>Wall following (paper V): APF eq. 15-17 on the scan, PCL RANSAC wall line, heading law; one reference per scan.</description>
    </class>
  </library>

  <!-- system -->

</class_libraries>
