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
include(GNUInstallDirs)

option(SKYTRACK_USE_CCACHE "Compile through ccache when it is installed" ON)
option(SKYTRACK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SKYTRACK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SKYTRACK_FUZZ "Build only the libFuzzer targets (tests/fuzz, needs clang) and their libraries" OFF)

if(SKYTRACK_USE_CCACHE)
  find_program(CCACHE_PROGRAM ccache)
  if(CCACHE_PROGRAM)
    set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  endif()
endif()

# Sanitizer build (Development section of README.md): every target, third-party code compiled
# here included, with AddressSanitizer + UndefinedBehaviorSanitizer; UB is fatal. The tests get
# the runtime options (and the LeakSanitizer suppressions for Mesa's own leaks) through ctest
# (tests/CMakeLists.txt).
option(SKYTRACK_SANITIZE "Build with -fsanitize=address,undefined (tests run under ASan/UBSan/LSan)" OFF)
if(SKYTRACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings apply to project targets only (not to third-party headers, which are SYSTEM).
add_library(skytrack_warnings INTERFACE)
target_compile_options(skytrack_warnings INTERFACE -Wall -Wextra -Wpedantic)

# Everything includes as "component/header.h" from the repository root.
set(SKYTRACK_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(SKYTRACK_SCENES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(SKYTRACK_SCENARIOS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenarios)

# Third-party dependencies, all Debian 12 packages installed by tools/install-deps.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# libyaml (the reference YAML parser, fuzzed upstream) behind core/yaml.h.
find_path(LIBYAML_INCLUDE_DIR yaml.h REQUIRED)
find_library(LIBYAML_LIBRARY yaml REQUIRED)
add_library(skytrack_libyaml INTERFACE)
target_include_directories(skytrack_libyaml SYSTEM INTERFACE ${LIBYAML_INCLUDE_DIR})
target_link_libraries(skytrack_libyaml INTERFACE ${LIBYAML_LIBRARY})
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
# FFmpeg (media/: STANAG 4609 export and import): Debian's libavformat-dev, libavcodec-dev,
# libavutil-dev, libswscale-dev, through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)

# The fuzz build (tests/fuzz/README.md): the readers' libraries instrumented for libFuzzer, ASan
# and UBSan, the fuzz targets and their ctest smoke runs; nothing else.
if(SKYTRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SKYTRACK_FUZZ=ON needs clang (libFuzzer): configure a separate build with "
      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ (Debian packages clang-14 and "
      "libclang-rt-14-dev); the compiler here is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(core)
  add_subdirectory(scenario)
  enable_testing()
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(scenario)
add_subdirectory(sim)
add_subdirectory(tracker)
add_subdirectory(control)
add_subdirectory(media)
add_subdirectory(detect)
add_subdirectory(eval)
add_subdirectory(learn)
add_subdirectory(cluster)
add_subdirectory(experiment)
add_subdirectory(report)
add_subdirectory(app)
add_subdirectory(tools)

# `cmake --install build`: the command and the meshes a scenario without assets_dir falls back on.
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/skytrack/scenes)

if(SKYTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SKYTRACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
