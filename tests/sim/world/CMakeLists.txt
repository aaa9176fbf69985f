skytrack_add_test(test_sim_world SOURCES world_test.cc LIBS skytrack_world)
