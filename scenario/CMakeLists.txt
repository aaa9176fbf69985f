# scenario: the scenario file format (YAML) -> typed, validated structs, and back.
# Depends on core (errors, the strict YAML reader) only.
add_library(skytrack_scenario
  scenario.cc
  parse.cc
  validate.cc
  emit.cc
  paths.cc
)
target_include_directories(skytrack_scenario PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_scenario PUBLIC skytrack_core PRIVATE skytrack_warnings)
# Where a scenario that does not name assets_dir finds the meshes when ../scenes is not there
# (docs/scenarios.md, "Where the meshes are found").
target_compile_definitions(skytrack_scenario PRIVATE
  SKYTRACK_SOURCE_SCENES_DIR="${SKYTRACK_SCENES_DIR}"
  SKYTRACK_INSTALLED_SCENES_DIR="${CMAKE_INSTALL_FULL_DATADIR}/skytrack/scenes")
