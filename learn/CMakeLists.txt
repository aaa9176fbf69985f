# learn: what the learned comparators are trained on and with.
#   skytrack_learn_data  the simulated re-identification dataset, the Market-1501 layout, the
#                        scene randomizer, the tracklet dataset's writer, reader and sampler
#                        (no torch)
#   skytrack_learn       training (libtorch in train.cc only), scoring and distance calibration
add_library(skytrack_learn_data
  market.cc
  scene_randomizer.cc
  reid_dataset.cc
  sequence_chips.cc
  tracklets_dataset.cc
  tracklets_io.cc
  tracklet_sampler.cc
)
target_include_directories(skytrack_learn_data PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_learn_data
  PUBLIC skytrack_core skytrack_scenario skytrack_sim skytrack_tracker_base skytrack_opencv
  PRIVATE nlohmann_json::nlohmann_json skytrack_warnings)

# Training (torch in train.cc only) and scoring / calibration through the torch-free embedder.
find_package(Torch REQUIRED)
add_library(skytrack_learn
  train.cc
  calibration.cc
  reid_eval.cc
  deepekf_data.cc
  deepekf_train.cc
  deepekf_eval.cc
  reacquire_calibration.cc
  fuser_calibration.cc
)
target_link_libraries(skytrack_learn
  PUBLIC skytrack_learn_data skytrack_eval skytrack_tracker_learned nlohmann_json::nlohmann_json
  PRIVATE ${TORCH_LIBRARIES} skytrack_warnings)
