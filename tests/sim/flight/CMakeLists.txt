skytrack_add_test(test_sim_flight
  SOURCES platform_test.cc gimbal_test.cc zoom_test.cc sensor_test.cc aim_test.cc command_test.cc
  LIBS skytrack_flight skytrack_terrain skytrack_core)
