skytrack_add_test(test_tracker
  SOURCES
    pixel_ekf_test.cc
    geo_ekf_test.cc
    ssd_fuser_test.cc
    greedy_test.cc
    sequence_test.cc
    configurations_test.cc
  LIBS skytrack_tracker)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mht/CMakeLists.txt)
  add_subdirectory(mht)
endif()
