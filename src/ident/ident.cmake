# ident: identification of the vehicle (excitation, frequency responses, Ceres fits of the paper's
# structures, VAF) and gain design (docs/identification.md): ROS-free library, excitation
# nodelet, the identify / design_gains commands, tests. Paths relative to the package root.
add_library(uav_ident src/ident/excitation.cpp src/ident/frequency_response.cpp src/ident/transfer_function_fit.cpp
            src/ident/identification.cpp src/ident/gain_design.cpp src/ident/synthetic_flight.cpp)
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
