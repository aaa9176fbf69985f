# Tests mirror the source: tests/<component>/..., one GoogleTest executable per component.
find_package(GTest REQUIRED)
include(GoogleTest)

# skytrack_add_test(NAME SOURCES... LIBS ...) : one gtest executable, registered with ctest.
function(skytrack_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main skytrack_warnings)
  target_compile_definitions(${name} PRIVATE
    SKYTRACK_SOURCE_DIR="${SKYTRACK_ROOT}"
    SKYTRACK_SCENES_DIR="${SKYTRACK_SCENES_DIR}"
    SKYTRACK_SCENARIOS_DIR="${SKYTRACK_SCENARIOS_DIR}"
    SKYTRACK_REFERENCE_DIR="${SKYTRACK_REFERENCE_DIR}"
    SKYTRACK_BINARY="$<TARGET_FILE:skytrack>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(component core geometry scenario sim tracker eval experiment app scenarios learn)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
