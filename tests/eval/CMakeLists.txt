# Library tests: assignment, metrics on hand-computed cases, the TrackEval reference sequences.
skytrack_add_test(test_eval
  SOURCES assignment_test.cc eao_test.cc metrics_test.cc reference_test.cc
  LIBS skytrack_eval skytrack_core)
