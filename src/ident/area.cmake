# ident: identification of the airframe from flight records (the paper's identification step):
# sweep/PRBS excitation and the excursion box, Welch frequency response and coherence, Ceres fits
# of H1, H2, H4, H5, and gain design with margins on the identified model (ROS-free).
add_library(uav_ident src/ident/excitation.cpp src/ident/frequency_response.cpp src/ident/gain_design.cpp
  src/ident/identify.cpp src/ident/tf_fit.cpp)
target_link_libraries(uav_ident uav_controller uav_model Ceres::ceres)
if(CATKIN_ENABLE_TESTING)
  uav_add_gtest(test_excitation test/ident/test_excitation.cpp LIBS uav_ident)
  uav_add_gtest(test_frequency_response test/ident/test_frequency_response.cpp LIBS uav_ident)
  uav_add_gtest(test_tf_fit test/ident/test_tf_fit.cpp LIBS uav_ident)
  uav_add_gtest(test_gain_design test/ident/test_gain_design.cpp LIBS uav_ident)
  uav_add_gtest(test_identify test/ident/test_identify.cpp LIBS uav_ident)
  foreach(t test_tf_fit test_gain_design test_identify)
    if(TARGET ${t})
      target_compile_definitions(${t} PRIVATE UAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    endif()
  endforeach()
endif()
install(TARGETS uav_ident
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
