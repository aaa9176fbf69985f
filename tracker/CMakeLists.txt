# tracker: sequence input, signature comparators, similarity fuser, associators, configurations.
# Never links sim/: it runs on any MOTChallenge-format sequence, simulated or real.
# tracker/mht/ is its own library (skytrack_tracker_mht), linked into skytrack_tracker.
add_library(skytrack_tracker_base
  pixel_ekf.cc
  ssd.cc
  fuser.cc
)
target_link_libraries(skytrack_tracker_base
  PUBLIC skytrack_core skytrack_geometry skytrack_opencv Eigen3::Eigen
  PRIVATE skytrack_warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mht/CMakeLists.txt)
  add_subdirectory(mht)
endif()

add_library(skytrack_tracker INTERFACE)
target_link_libraries(skytrack_tracker INTERFACE skytrack_tracker_base)
if(TARGET skytrack_tracker_mht)
  target_link_libraries(skytrack_tracker INTERFACE skytrack_tracker_mht)
endif()
