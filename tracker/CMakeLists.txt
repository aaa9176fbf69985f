# tracker: sequence input, signature comparators, similarity fuser, associators, configurations.
# Never links sim/: it runs on any MOTChallenge-format sequence, simulated or real.
#   skytrack_tracker_options  the typed option tables (options.h): each part's table lives beside
#                             its options struct and checks it (IsValid), so every part links it
#   skytrack_tracker_hypothesiser  the gate-and-score step every associator calls, the
#                                 counters merge rule (counters.h) and the chi-square gates
#                                 (chi_square.h)
#   skytrack_tracker_base  comparators (pixel EKF, geo EKF, SSD), fuser, greedy, sequence input
#   skytrack_tracker_mht   tracker/mht/: the MHT associator (its own library)
#   skytrack_tracker_reacquire  reacquire.h: the store of lost identities and its matching step
#                               (core, the option tables); the stage that wraps an associator with
#                               it (reacquire_stage.h) is in skytrack_tracker_base
#   skytrack_tracker       options, parts, configurations and RunTracker (links both; what app/ links)
add_library(skytrack_tracker_options options.cc)
target_include_directories(skytrack_tracker_options PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_tracker_options
  PUBLIC skytrack_core
  PRIVATE skytrack_warnings)

add_library(skytrack_tracker_hypothesiser hypothesiser.cc counters.cc chi_square.cc)
target_include_directories(skytrack_tracker_hypothesiser PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_tracker_hypothesiser
  PUBLIC skytrack_core skytrack_opencv
  PRIVATE skytrack_warnings)

add_library(skytrack_tracker_base
  pixel_ekf.cc
  geo_ekf.cc
  ssd.cc
  fuser.cc
  adaptive_fuser.cc
  greedy.cc
  sequence.cc
  track_class.cc
  reacquire_stage.cc
)
target_include_directories(skytrack_tracker_base PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_tracker_base
  PUBLIC skytrack_core skytrack_geometry skytrack_opencv Eigen3::Eigen skytrack_tracker_hypothesiser
         skytrack_tracker_options skytrack_tracker_reacquire
  PRIVATE nlohmann_json::nlohmann_json skytrack_warnings)

add_library(skytrack_tracker_reacquire reacquire.cc)
target_include_directories(skytrack_tracker_reacquire PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_tracker_reacquire
  PUBLIC skytrack_core skytrack_tracker_options
  PRIVATE skytrack_warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mht/CMakeLists.txt)
  add_subdirectory(mht)
endif()

add_library(skytrack_tracker configurations.cc run.cc parts.cc tracker_file.cc)
target_link_libraries(skytrack_tracker
  PUBLIC skytrack_tracker_base
  PRIVATE skytrack_warnings)
target_link_libraries(skytrack_tracker PUBLIC skytrack_tracker_mht)
# Where learned parts find their weights by default (--models overrides).
target_compile_definitions(skytrack_tracker PRIVATE SKYTRACK_MODELS_DIR="${SKYTRACK_ROOT}/models")

# tracker/learned/: learned comparators' inference (the one place libtorch enters tracker/).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/learned/CMakeLists.txt)
  add_subdirectory(learned)
endif()
