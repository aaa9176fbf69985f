skytrack_add_test(test_tracker
  SOURCES
    pixel_ekf_test.cc
    geo_ekf_test.cc
    ssd_fuser_test.cc
    fuser_test.cc
    adaptive_fuser_test.cc
    greedy_test.cc
    counters_test.cc
    sequence_test.cc
    configurations_test.cc
    golden_tracks_test.cc
    hypothesiser_test.cc
    chi_square_test.cc
    options_test.cc
    option_rules_test.cc
    tracker_file_test.cc
    track_class_test.cc
    reacquire_test.cc
    reacquire_stage_test.cc
  LIBS skytrack_tracker skytrack_tracker_reacquire)

# Runs the skytrack executable (SKYTRACK_BINARY); built after it.
skytrack_add_test(test_track_command SOURCES track_command_test.cc LIBS skytrack_core skytrack_opencv)
add_dependencies(test_track_command skytrack)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mht/CMakeLists.txt)
  add_subdirectory(mht)
endif()
