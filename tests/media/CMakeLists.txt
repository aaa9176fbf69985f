skytrack_add_test(test_media SOURCES stanag4609_test.cc end_to_end_test.cc
  LIBS skytrack_media skytrack_detect skytrack_tracker skytrack_eval skytrack_sim skytrack_scenario
       skytrack_geometry skytrack_core skytrack_opencv)
