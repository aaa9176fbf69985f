# tracker/mht: track-oriented MHT associator and its MWIS solver. Depends only on the tracker
# interfaces (associator.h, comparator.h, observation.h), the shared gate-and-score step
# (hypothesiser.h), the option tables (options.h: MhtOptionTable, MhtOptions::IsValid), core and
# OpenCV core (observation chips);
# the comparator (EKF, SSD, fuser) is injected.
add_library(skytrack_tracker_mht
  mht.cc
  mwis.cc
)
target_link_libraries(skytrack_tracker_mht
  PUBLIC skytrack_core skytrack_opencv skytrack_tracker_hypothesiser skytrack_tracker_options
  PRIVATE skytrack_warnings)
