# sim/flight: fixed-wing platform, gimbal, zoom schedule, camera assembly, MISB metadata rows.
# Depends on geometry, the scenario types (scenario/scenario.h, structs only: no link) and the
# terrain heights of sim/world (skytrack_terrain: no Bullet), for gimbal aim keyframes.
add_library(skytrack_flight
  commands.cc
  flight.cc
  gimbal.cc
  platform.cc
  sensor.cc
  zoom.cc
)
target_include_directories(skytrack_flight PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_flight
  PUBLIC skytrack_geometry
  PRIVATE skytrack_terrain
  PRIVATE skytrack_core
  PRIVATE skytrack_warnings)
