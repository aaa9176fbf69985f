cmake_minimum_required(VERSION 3.25)
project(skytrack VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: benchmarks and scenario tests are meant to run optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SKYTRACK_USE_CCACHE "Compile through ccache when it is installed" ON)
option(SKYTRACK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SKYTRACK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

if(SKYTRACK_USE_CCACHE)
  find_program(CCACHE_PROGRAM ccache)
  if(CCACHE_PROGRAM)
    set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  endif()
endif()

# Warnings apply to project targets only (not to third-party headers, which are SYSTEM).
add_library(skytrack_warnings INTERFACE)
target_compile_options(skytrack_warnings INTERFACE -Wall -Wextra -Wpedantic)

# Everything includes as "component/header.h" from the repository root.
set(SKYTRACK_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(SKYTRACK_SCENES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(SKYTRACK_SCENARIOS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenarios)
set(SKYTRACK_REFERENCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared/reference CACHE PATH
    "Reference data for metrics tests (tests skip when absent)")

# Third-party dependencies, all Debian 12 packages installed by tools/install-deps.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
add_library(skytrack_geographiclib INTERFACE)
target_include_directories(skytrack_geographiclib SYSTEM INTERFACE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(skytrack_geographiclib INTERFACE ${GeographicLib_LIBRARIES})
find_package(Threads REQUIRED)
# OpenCV: only core, imgproc and imgcodecs are installed (libopencv-dev would pull in every module).
find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(m core imgproc imgcodecs)
  find_library(OpenCV_${m}_LIBRARY opencv_${m} REQUIRED)
  add_library(opencv_${m}_imported UNKNOWN IMPORTED)
  set_target_properties(opencv_${m}_imported PROPERTIES IMPORTED_LOCATION ${OpenCV_${m}_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${OpenCV_INCLUDE_DIR})
endforeach()
add_library(skytrack_opencv INTERFACE)
target_link_libraries(skytrack_opencv INTERFACE opencv_core_imported opencv_imgproc_imported opencv_imgcodecs_imported)

add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(scenario)
add_subdirectory(sim)
add_subdirectory(tracker)
add_subdirectory(eval)
add_subdirectory(learn)
add_subdirectory(experiment)
add_subdirectory(app)
add_subdirectory(tools)

if(SKYTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SKYTRACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
