skytrack_add_test(test_scenario SOURCES load_test.cc roundtrip_test.cc paths_test.cc gimbal_aim_test.cc
  LIBS skytrack_scenario)
# The command-line tests run the skytrack binary, so it must be built first.
skytrack_add_test(test_scenario_cli SOURCES cli_test.cc LIBS skytrack_core)
add_dependencies(test_scenario_cli skytrack)
