skytrack_add_test(test_cluster SOURCES slurm_test.cc LIBS skytrack_cluster skytrack_core)

# Through a real Slurm (tools/slurm-local): runs only with SKYTRACK_SLURM_TESTS=1 (root, the
# slurm-wlm and munge packages); skipped with a message otherwise. ctest -L slurm.
add_executable(test_cluster_slurm slurm_cluster_test.cc)
target_link_libraries(test_cluster_slurm PRIVATE GTest::gtest GTest::gtest_main skytrack_warnings
  nlohmann_json::nlohmann_json)
target_include_directories(test_cluster_slurm PRIVATE ${SKYTRACK_ROOT})
target_compile_definitions(test_cluster_slurm PRIVATE SKYTRACK_SOURCE_DIR="${SKYTRACK_ROOT}"
  SKYTRACK_BINARY="$<TARGET_FILE:skytrack>")
add_dependencies(test_cluster_slurm skytrack)
gtest_discover_tests(test_cluster_slurm DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slurm TIMEOUT 600
  RESOURCE_LOCK skytrack_slurm_cluster)  # one local cluster at a time (ports)
