# mavlink: the bridge to a PX4 / ArduPilot flight controller. MAVLink 2 common-dialect C headers
# are generated at build time by mavgen (pymavlink, from catkin_ws/venv made by
# scripts/install_deps.sh) from the message definitions pymavlink ships; none are committed.
# catkin_ws/venv: catkin_ws/src/uav_indoor_nav is the package directory.
get_filename_component(UAV_MAVLINK_VENV "${PROJECT_SOURCE_DIR}/../../venv" ABSOLUTE)
set(UAV_MAVLINK_PYTHON "${UAV_MAVLINK_VENV}/bin/python")
execute_process(
  COMMAND "${UAV_MAVLINK_PYTHON}" -c "import os, pymavlink; print(os.path.join(os.path.dirname(pymavlink.__file__), 'dialects', 'v20', 'common.xml'))"
  OUTPUT_VARIABLE UAV_MAVLINK_COMMON_XML OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _uav_mavlink_rc)
if(NOT _uav_mavlink_rc EQUAL 0 OR NOT EXISTS "${UAV_MAVLINK_COMMON_XML}")
  message(FATAL_ERROR "mavlink: pymavlink not found in ${UAV_MAVLINK_VENV}; run scripts/install_deps.sh")
endif()
get_filename_component(_uav_mavlink_xml_dir "${UAV_MAVLINK_COMMON_XML}" DIRECTORY)
set(UAV_MAVLINK_GEN_DIR "${CMAKE_CURRENT_BINARY_DIR}/mavlink_c")
add_custom_command(
  OUTPUT "${UAV_MAVLINK_GEN_DIR}/common/mavlink.h"
  COMMAND "${UAV_MAVLINK_PYTHON}" -m pymavlink.tools.mavgen --lang=C --wire-protocol=2.0
          --output=${UAV_MAVLINK_GEN_DIR} "${UAV_MAVLINK_COMMON_XML}" > /dev/null
  DEPENDS "${UAV_MAVLINK_COMMON_XML}" "${_uav_mavlink_xml_dir}/standard.xml" "${_uav_mavlink_xml_dir}/minimal.xml"
  COMMENT "mavgen: MAVLink 2 common-dialect C headers")
add_custom_target(uav_mavlink_headers DEPENDS "${UAV_MAVLINK_GEN_DIR}/common/mavlink.h")

# ROS-free library: url, codec (the only user of the generated headers), clock offset, bridge core, transports.
add_library(uav_mavlink src/mavlink/bridge_core.cpp src/mavlink/clock_offset.cpp src/mavlink/codec.cpp
  src/mavlink/transport.cpp src/mavlink/url.cpp)
add_dependencies(uav_mavlink uav_mavlink_headers)
# -isystem: the generated headers are not ours (no warnings from them); the directory exists only after mavgen.
target_compile_options(uav_mavlink PRIVATE -isystem "${UAV_MAVLINK_GEN_DIR}")

add_library(uav_mavlink_nodelet src/mavlink/mavlink_nodelet.cpp src/mavlink/mavlink_ros.cpp)
target_link_libraries(uav_mavlink_nodelet uav_mavlink ${catkin_LIBRARIES} pthread)
add_dependencies(uav_mavlink_nodelet ${UAV_GENERATED_DEPS})

install(TARGETS uav_mavlink uav_mavlink_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
catkin_install_python(PROGRAMS test/mavlink/autopilot_peer.py test/mavlink/sim_autopilot_shim.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_mavlink test/mavlink/test_mavlink.cpp LIBS uav_mavlink)
  if(TARGET test_mavlink)
    add_dependencies(test_mavlink uav_mavlink_headers)
    target_compile_options(test_mavlink PRIVATE -isystem "${UAV_MAVLINK_GEN_DIR}")
  endif()
  add_rostest(test/mavlink/mavlink_udp.test)
  add_rostest(test/mavlink/mavlink_serial.test)
  add_rostest(test/mavlink/hover_push_mavlink.test)
endif()
