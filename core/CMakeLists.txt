# core: value types, errors, MOTChallenge I/O, the strict YAML reader, the linear assignment. Depends on the standard
# library and (privately, behind core/yaml.h) libyaml.
add_library(skytrack_core
  error.cc
  types.cc
  mot_io.cc
  yaml.cc
  file_io.cc
  progress.cc
  assignment.cc
)
target_include_directories(skytrack_core PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_core PRIVATE skytrack_libyaml skytrack_warnings)
