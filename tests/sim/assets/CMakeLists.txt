skytrack_add_test(test_sim_assets
  SOURCES model_test.cc pose_test.cc
  LIBS skytrack_assets)
