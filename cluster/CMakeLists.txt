# cluster: submitting sharded work (sweeps, dataset generation) to Slurm as a job array and a
# dependent merge job. Depends on core only; knows nothing of what a shard computes.
add_library(skytrack_cluster slurm.cc)
target_include_directories(skytrack_cluster PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_cluster
  PUBLIC skytrack_core nlohmann_json::nlohmann_json
  PRIVATE skytrack_warnings)
