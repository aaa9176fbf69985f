if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mht/CMakeLists.txt)
  add_subdirectory(mht)
endif()
