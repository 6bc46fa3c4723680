# ident: identification of the vehicle (excitation, frequency responses, Ceres fits of the paper's
# structures, VAF) and gain design (docs/identification.md): ROS-free library, excitation
# nodelet, the identify / design_gains commands, tests. Paths relative to the package root.
add_library(uav_ident src/ident/excitation.cpp src/ident/frequency_response.cpp src/ident/gain_design.cpp
            src/ident/identification.cpp src/ident/synthetic_flight.cpp src/ident/transfer_function_fit.cpp)
target_link_libraries(uav_ident uav_controller uav_model Ceres::ceres)

if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_ident test/ident/test_ident.cpp LIBS uav_ident)
  if(TARGET test_ident)
    target_compile_definitions(test_ident PRIVATE UAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
endif()

install(TARGETS uav_ident
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})

# The excitation nodelet (mode:=identify).
add_library(uav_ident_nodelet src/ident/excitation_nodelet.cpp src/ident/excitation_ros.cpp)
target_link_libraries(uav_ident_nodelet uav_ident ${catkin_LIBRARIES})
add_dependencies(uav_ident_nodelet ${UAV_GENERATED_DEPS})

# The commands: identify (bags -> identified.yaml, CSVs, Bode PNGs), design_gains (-> gains YAML).
add_executable(identify src/ident/identify_main.cpp)
target_link_libraries(identify uav_ident ${catkin_LIBRARIES})
add_dependencies(identify ${UAV_GENERATED_DEPS})
add_executable(design_gains src/ident/design_gains_main.cpp)
target_link_libraries(design_gains uav_ident yaml-cpp)
set_target_properties(identify design_gains PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/bode_plot.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS uav_ident_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS design_gains identify RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# Ceres' AutoDiff headers trip GCC 12's -Warray-bounds on their fixed-size Jet arrays (a known
# false positive of the header, not of this code).
set_source_files_properties(src/ident/transfer_function_fit.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)

if(CATKIN_ENABLE_TESTING)
  # The workflow end to end: a shortened identification flight, identify, design_gains, bad inputs.
  catkin_install_python(PROGRAMS test/ident/identify_e2e_checker.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  add_rostest(test/ident/identify_e2e.test)
endif()

# Figures on the exact models (docs/identification.md).
add_executable(bench_ident src/ident/bench_ident.cpp)
target_link_libraries(bench_ident uav_ident)
set_target_properties(bench_ident PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS bench_ident RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
