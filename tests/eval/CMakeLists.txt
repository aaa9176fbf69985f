skytrack_add_test(test_eval
  SOURCES reference_test.cc
  LIBS skytrack_eval skytrack_core)
