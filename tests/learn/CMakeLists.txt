# learn: the dataset, training, inference and the commands. One executable (a torch process costs
# ~1 s to start); its sources are torch-free, the networks run through the libraries.
skytrack_add_test(test_learn
  SOURCES dataset_test.cc train_test.cc siamese_test.cc shipped_model_test.cc cmd_test.cc deepekf_test.cc fuser_calibration_test.cc
  LIBS skytrack_learn skytrack_learn_data skytrack_tracker_learned skytrack_tracker skytrack_tracker_base
       nlohmann_json::nlohmann_json)
add_dependencies(test_learn skytrack)

# The tracklet dataset, its loader and sampler, and the shared scene randomizer: torch-free, a
# small executable of its own.
skytrack_add_test(test_learn_tracklets
  SOURCES tracklets_test.cc scene_randomizer_test.cc
  LIBS skytrack_learn_data skytrack_tracker_base skytrack_scenario nlohmann_json::nlohmann_json)
add_dependencies(test_learn_tracklets skytrack)
