# Tests mirror the source: tests/<component>/..., one GoogleTest executable per component.
find_package(GTest REQUIRED)
include(GoogleTest)

# Sanitizer build: the runtime options every test runs with (the programs a test starts inherit
# them). Leaks are suppressed only inside Mesa's libraries (tools/sanitize/lsan.supp).
# A test added with add_test rather than skytrack_add_test sets it itself:
#   set_tests_properties(NAME PROPERTIES ENVIRONMENT "${SKYTRACK_TEST_ENVIRONMENT}")
set(SKYTRACK_TEST_ENVIRONMENT "")
if(SKYTRACK_SANITIZE)
  set(SKYTRACK_TEST_ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
    "LSAN_OPTIONS=suppressions=${SKYTRACK_ROOT}/tools/sanitize/lsan.supp"
    "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()

# skytrack_add_test(NAME SOURCES... LIBS ...) : one gtest executable, registered with ctest.
function(skytrack_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main skytrack_warnings)
  target_include_directories(${name} PRIVATE ${SKYTRACK_ROOT})  # tests/common/*.h
  target_compile_definitions(${name} PRIVATE
    SKYTRACK_SOURCE_DIR="${SKYTRACK_ROOT}"
    SKYTRACK_SCENES_DIR="${SKYTRACK_SCENES_DIR}"
    SKYTRACK_SCENARIOS_DIR="${SKYTRACK_SCENARIOS_DIR}"
    SKYTRACK_BINARY="$<TARGET_FILE:skytrack>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  # The environment is a list, which gtest_discover_tests' PROPERTIES would split into separate
  # arguments; a ctest include file read after the discovered tests' sets it instead.
  if(SKYTRACK_SANITIZE)
    set(env_script ${CMAKE_CURRENT_BINARY_DIR}/${name}_environment.cmake)
    file(WRITE ${env_script}
         "if(${name}_TESTS)\n"
         "  set_tests_properties(\${${name}_TESTS} PROPERTIES ENVIRONMENT \"${SKYTRACK_TEST_ENVIRONMENT}\")\n"
         "endif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${env_script})
  endif()
endfunction()

foreach(component core geometry scenario sim tracker control media detect eval experiment report app scenarios learn cluster)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()

