skytrack_add_test(test_core SOURCES mot_io_test.cc events_io_test.cc yaml_test.cc file_io_test.cc
  progress_test.cc input_files_test.cc assignment_test.cc
  LIBS skytrack_core)
