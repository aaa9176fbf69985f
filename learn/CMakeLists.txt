# learn: what the learned comparators are trained on and with.
#   skytrack_learn_data  the simulated re-identification dataset, the Market-1501 layout, the
#                        distance calibration (no torch)
#   skytrack_learn       models' training (libtorch, in train.cc only; added with the models)
add_library(skytrack_learn_data
  market.cc
  reid_dataset.cc
)
target_include_directories(skytrack_learn_data PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_learn_data
  PUBLIC skytrack_core skytrack_scenario skytrack_sim skytrack_tracker_base skytrack_opencv
  PRIVATE nlohmann_json::nlohmann_json skytrack_warnings)
