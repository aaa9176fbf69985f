# tracker/learned: inference of learned comparators (libtorch). Torch headers are included by
# reid_net.cc only; everything else sees the torch-free embedder.h.
find_package(Torch REQUIRED)
add_library(skytrack_tracker_learned reid_net.cc)
target_include_directories(skytrack_tracker_learned PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_tracker_learned
  PUBLIC skytrack_core skytrack_opencv
  PRIVATE ${TORCH_LIBRARIES} skytrack_warnings)
