# Benchmarks (Google Benchmark), see bench/README.md. Build Release; run e.g.
# ./build/bench/tracker/bench_tracker.
find_package(benchmark REQUIRED)
function(skytrack_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main
    skytrack_warnings)
  target_compile_definitions(${name} PRIVATE SKYTRACK_SOURCE_DIR="${SKYTRACK_ROOT}"
    SKYTRACK_SCENES_DIR="${SKYTRACK_SCENES_DIR}" SKYTRACK_SCENARIOS_DIR="${SKYTRACK_SCENARIOS_DIR}")
endfunction()
foreach(component sim tracker eval learn experiment)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
