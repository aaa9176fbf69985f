# experiment: simulate -> track with each configuration -> evaluate; the scenario regression.
# The one place that joins sim/ and tracker/ (through files: the tracker reads the sequence dir).
add_library(skytrack_experiment experiment.cc regress.cc seeds.cc closed_loop.cc family.cc search.cc
  plan.cc sample_task.cc workers.cc merge.cc breaking_points.cc)
target_include_directories(skytrack_experiment PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_experiment
  PUBLIC skytrack_core skytrack_scenario skytrack_eval skytrack_tracker nlohmann_json::nlohmann_json
  PRIVATE skytrack_sim skytrack_control skytrack_warnings)
