# libFuzzer targets (built only with -DSKYTRACK_FUZZ=ON, clang): the scenario reader and the
# MOTChallenge readers, each with a short smoke run registered in ctest (label "fuzz").
set(SKYTRACK_FUZZ_SECONDS 20 CACHE STRING "Length of each fuzz smoke run in ctest (seconds)")

foreach(target fuzz_scenario fuzz_mot_io)
  add_executable(${target} ${target}.cc)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE skytrack_core skytrack_warnings)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
target_link_libraries(fuzz_scenario PRIVATE skytrack_scenario)
target_compile_definitions(fuzz_scenario PRIVATE SKYTRACK_SCENARIOS_DIR="${SKYTRACK_SCENARIOS_DIR}")

foreach(kind scenario mot)
  if(kind STREQUAL "scenario")
    set(target fuzz_scenario)
  else()
    set(target fuzz_mot_io)
  endif()
  set(work ${CMAKE_CURRENT_BINARY_DIR}/${target})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME ${target}_smoke
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh $<TARGET_FILE:${target}> ${kind}
            ${SKYTRACK_ROOT} ${work} ${SKYTRACK_FUZZ_SECONDS})
  set_tests_properties(${target}_smoke PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()
