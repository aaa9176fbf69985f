# sim/pipeline: the assembled simulator (skytrack_sim): scene building, truth, detector model,
# image effects, occlusion causes, the event finder, the frame loop and the sequence-directory
# writer.
# Depends on every other sim/ library, geometry, scenario, core and OpenCV.
add_library(skytrack_sim
  random.cc
  truth.cc
  detector.cc
  effects.cc
  scene.cc
  occlusion.cc
  events.cc
  simulator.cc
)
target_include_directories(skytrack_sim PUBLIC ${SKYTRACK_ROOT})
target_link_libraries(skytrack_sim
  PUBLIC skytrack_core skytrack_scenario skytrack_world skytrack_render skytrack_assets
         skytrack_flight skytrack_geometry skytrack_detect skytrack_opencv Threads::Threads
  PRIVATE skytrack_warnings)
