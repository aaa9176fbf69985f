skytrack_add_test(test_sim_assets
  SOURCES model_test.cc pose_test.cc
  LIBS skytrack_assets)
# The committed scenes/ must be exactly what tools/make-assets writes.
if(TARGET make-assets)
  target_sources(test_sim_assets PRIVATE make_assets_test.cc)
  target_compile_definitions(test_sim_assets PRIVATE MAKE_ASSETS_BINARY="$<TARGET_FILE:make-assets>")
  add_dependencies(test_sim_assets make-assets)
endif()
