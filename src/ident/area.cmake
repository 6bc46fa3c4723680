# ident: identification of the airframe from flight records (the paper's identification step):
# sweep/PRBS excitation and the excursion box, Welch frequency response and coherence, Ceres fits
# of H1, H2, H4, H5, and gain design with margins on the identified model (ROS-free).
add_library(uav_ident src/ident/excitation.cpp src/ident/frequency_response.cpp src/ident/gain_design.cpp
  src/ident/identify.cpp src/ident/identify_session.cpp src/ident/stick_channel.cpp
  src/ident/tf_fit.cpp)
target_link_libraries(uav_ident uav_controller uav_model Ceres::ceres)
if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_excitation test/ident/test_excitation.cpp LIBS uav_ident)
  uav_add_gtest(test_frequency_response test/ident/test_frequency_response.cpp LIBS uav_ident)
  uav_add_gtest(test_tf_fit test/ident/test_tf_fit.cpp LIBS uav_ident)
  uav_add_gtest(test_gain_design test/ident/test_gain_design.cpp LIBS uav_ident)
  uav_add_gtest(test_identify_session test/ident/test_identify_session.cpp LIBS uav_ident)
  uav_add_gtest(test_vehicle_margins test/ident/test_vehicle_margins.cpp LIBS uav_ident)
  uav_add_gtest(test_identify test/ident/test_identify.cpp LIBS uav_ident)
  foreach(t test_tf_fit test_gain_design test_vehicle_margins test_identify)
    if(TARGET ${t})
      target_compile_definitions(${t} PRIVATE UAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    endif()
  endforeach()
endif()

add_library(uav_ident_nodelet src/ident/identify_nodelet.cpp src/ident/identify_ros.cpp)
target_link_libraries(uav_ident_nodelet uav_ident uav_controller_nodelet uav_common ${catkin_LIBRARIES})  # toVehicleState
add_dependencies(uav_ident_nodelet ${UAV_GENERATED_DEPS})

install(TARGETS uav_ident uav_ident_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})

# The offline commands on an identification flight's bag (docs/identify.md): identify (rosbag
# API) and design_gains; the Bode plots by scripts/plot_bode.py (matplotlib).
add_executable(identify src/ident/design_command.cpp src/ident/identify_main.cpp)
add_dependencies(identify ${UAV_GENERATED_DEPS})
target_link_libraries(identify uav_ident yaml-cpp ${catkin_LIBRARIES})
target_compile_definitions(identify PRIVATE
  UAV_PLOT_BODE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/scripts/plot_bode.py")
add_executable(design_gains src/ident/design_command.cpp src/ident/design_gains_main.cpp)
target_link_libraries(design_gains uav_ident yaml-cpp)
install(TARGETS design_gains identify RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/plot_bode.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  # Writes real bags of closed-loop flights and runs the two commands on them as processes.
  catkin_add_gtest(test_identify_bag test/ident/test_identify_bag.cpp)
  if(TARGET test_identify_bag)
    add_dependencies(test_identify_bag identify design_gains ${UAV_GENERATED_DEPS})
    target_link_libraries(test_identify_bag uav_ident ${catkin_LIBRARIES} GTest::gtest_main)
    target_compile_definitions(test_identify_bag PRIVATE UAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      IDENTIFY_EXE="$<TARGET_FILE:identify>" DESIGN_GAINS_EXE="$<TARGET_FILE:design_gains>")
  endif()
  # Identification flights in the simulator (sim.launch mode:=identify), each on its own master.
  add_rostest(test/ident/identify_flight.test)
  add_rostest(test/ident/identify_abort.test)
endif()
