skytrack_add_test(test_sim_render
  SOURCES renderer_test.cc render_scene_test.cc
  LIBS skytrack_render skytrack_opencv)
