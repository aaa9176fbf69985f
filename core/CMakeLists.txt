# core: value types, errors, MOTChallenge I/O. Depends on nothing but the standard library.
add_library(skytrack_core
  error.cc
  types.cc
  mot_io.cc
  file_io.cc
)
target_include_directories(skytrack_core PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_core PRIVATE skytrack_warnings)
