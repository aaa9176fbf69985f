# eval: HOTA, CLEAR MOT, identity metrics, EAO (oUID, aUID), per-class scores,
# the per-event scorecard. Depends on core (the linear assignment: core/assignment.h).
add_library(skytrack_eval
  sequence.cc
  hota.cc
  clear.cc
  identity.cc
  eao.cc
  evaluate.cc
  classes.cc
  scorecard.cc
  reid.cc
)
target_link_libraries(skytrack_eval PUBLIC skytrack_core nlohmann_json::nlohmann_json
  PRIVATE skytrack_warnings)
