# control/: the closed loop's controller (docs/closed_loop.md). Reads only tracks and metadata:
# links geometry, core and the sensor-command types of sim/flight; never the tracker or sim/.
add_library(skytrack_control controller.cc)
target_include_directories(skytrack_control PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_control
  PUBLIC skytrack_core skytrack_geometry skytrack_flight Eigen3::Eigen
  PRIVATE skytrack_warnings)
