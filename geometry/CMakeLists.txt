# geometry: camera model, MISB attitudes, WGS-84 <-> local ENU, ray/ground intersection.
# Depends on core (FrameMetadata), Eigen and GeographicLib only.
add_library(skytrack_geometry
  attitude.cc
  camera.cc
  geodesy.cc
  metadata.cc
  misb0601.cc
  ray.cc
)
target_include_directories(skytrack_geometry PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_geometry
  PUBLIC skytrack_core Eigen3::Eigen skytrack_geographiclib
  PRIVATE skytrack_warnings)
