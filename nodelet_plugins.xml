<!-- Every nodelet of uav_indoor_nav; each library is built by its area in src/<area>/area.cmake. -->
<class_libraries>
</class_libraries>
