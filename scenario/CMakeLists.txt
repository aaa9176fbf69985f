# scenario: the scenario file format (YAML) -> typed, validated structs, and back.
# Depends on core (errors) and yaml-cpp only.
add_library(skytrack_scenario
  scenario.cc
  parse.cc
  validate.cc
  emit.cc
)
target_include_directories(skytrack_scenario PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_scenario PUBLIC skytrack_core PRIVATE yaml-cpp skytrack_warnings)
