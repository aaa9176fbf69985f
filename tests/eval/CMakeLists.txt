# Library tests: metrics on hand-computed cases, the TrackEval reference sequences.
skytrack_add_test(test_eval
  SOURCES eao_test.cc metrics_test.cc reference_test.cc trackeval_ties_test.cc
    reid_test.cc scorecard_test.cc classes_test.cc
  LIBS skytrack_eval skytrack_core)

# The command end to end (runs the skytrack binary through SKYTRACK_BINARY).
skytrack_add_test(test_eval_cmd
  SOURCES cmd_eval_test.cc
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_eval_cmd skytrack)
