skytrack_add_test(test_experiment SOURCES experiment_test.cc baseline_test.cc seeds_test.cc family_test.cc search_test.cc LIBS skytrack_experiment skytrack_eval skytrack_core)
# Short end-to-end runs (regress_test registers an extra configuration, so not in test_experiment)
# and the run/regress commands through the skytrack binary.
skytrack_add_test(test_experiment_runs SOURCES regress_test.cc run_folder_test.cc run_command_test.cc sweep_command_test.cc
  tracker_setup_command_test.cc closed_loop_test.cc
  LIBS skytrack_experiment skytrack_tracker skytrack_scenario skytrack_sim skytrack_flight skytrack_core)
add_dependencies(test_experiment_runs skytrack)
