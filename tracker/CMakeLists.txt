# tracker: comparators, fuser, associators. Never links sim/.
# tracker/mht/ is its own library (skytrack_tracker_mht), linked into skytrack_tracker.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mht/CMakeLists.txt)
  add_subdirectory(mht)
endif()
add_library(skytrack_tracker INTERFACE)
target_link_libraries(skytrack_tracker INTERFACE skytrack_core)
