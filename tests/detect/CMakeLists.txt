skytrack_add_test(test_detect SOURCES detect_test.cc
  LIBS skytrack_detect skytrack_sim skytrack_scenario skytrack_core skytrack_opencv)
