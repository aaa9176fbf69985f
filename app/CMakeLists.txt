# app: the skytrack command. Links every component; the only place that does.
add_executable(skytrack
  main.cc
  cmd_validate.cc
  cmd_simulate.cc
  cmd_track.cc
  cmd_eval.cc
  cmd_run.cc
  cmd_sweep.cc
  tracker_setup.cc
  cmd_trackers.cc
  cmd_dataset.cc
  cmd_train.cc
  cmd_eval_reid.cc
  cmd_calibrate_reacquire.cc
  cmd_calibrate_fuser.cc
  cmd_deepekf.cc
  cmd_report.cc
  cmd_media.cc
  cmd_detect.cc
)
target_compile_definitions(skytrack PRIVATE SKYTRACK_VERSION="${PROJECT_VERSION}"
  SKYTRACK_SCENES_DIR="${SKYTRACK_SCENES_DIR}" SKYTRACK_SCENARIOS_DIR="${SKYTRACK_SCENARIOS_DIR}")
target_link_libraries(skytrack PRIVATE skytrack_core skytrack_scenario skytrack_sim skytrack_flight skytrack_tracker
  skytrack_eval skytrack_experiment skytrack_learn skytrack_report skytrack_media skytrack_detect skytrack_cluster CLI11::CLI11 nlohmann_json::nlohmann_json skytrack_warnings)
set_target_properties(skytrack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS skytrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
