skytrack_add_test(test_geometry
  SOURCES camera_test.cc attitude_test.cc geodesy_test.cc metadata_test.cc misb0601_test.cc ray_test.cc
  LIBS skytrack_geometry)
