<!-- Every nodelet of uav_indoor_nav; each library is built by its area (src/<area>/area.cmake). -->
<class_libraries>

  <!-- controller -->

  <!-- simulator -->

  <!-- flow -->

  <!-- estimator -->

  <!-- planner -->

  <!-- system -->

</class_libraries>
