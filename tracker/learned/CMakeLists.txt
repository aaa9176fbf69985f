# tracker/learned: learned comparators. Torch headers are included by reid_net.cc and
# deepekf_net.cc only; the comparators (siamese.cc, deepekf.cc) and everything else see the
# torch-free embedder.h and deepekf_model.h.
find_package(Torch REQUIRED)
add_library(skytrack_tracker_learned reid_net.cc siamese.cc deepekf_features.cc deepekf_net.cc deepekf.cc
  learned_parts.cc)
target_include_directories(skytrack_tracker_learned PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_tracker_learned
  PUBLIC skytrack_core skytrack_geometry skytrack_opencv skytrack_tracker
  PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json skytrack_warnings)
