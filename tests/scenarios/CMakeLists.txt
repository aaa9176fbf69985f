# Scenario regression: both scenarios end to end (simulate, every tracker configuration,
# evaluate) at the baseline's reduced resolution, over the baseline's scenario seeds 1-10; fails
# when a score's mean falls more than max(margin, its 95 % interval) below the committed mean,
# or a headline figure below its floor (floors.json; then --update writes nothing either).
# About 2 min. Rewrite the baseline on purpose with
#   skytrack regress --update --seeds 1-10 --width 640 --height 360 --floors tests/scenarios/floors.json \
#     --baseline tests/scenarios/baseline.json scenarios/three_walkers_field.yaml scenarios/two_runners_road.yaml
add_test(NAME scenario_regression
  COMMAND skytrack regress --baseline ${CMAKE_CURRENT_SOURCE_DIR}/baseline.json
          --floors ${CMAKE_CURRENT_SOURCE_DIR}/floors.json
          --out ${CMAKE_CURRENT_BINARY_DIR}/runs
          ${SKYTRACK_SCENARIOS_DIR}/three_walkers_field.yaml
          ${SKYTRACK_SCENARIOS_DIR}/two_runners_road.yaml)
set_tests_properties(scenario_regression PROPERTIES TIMEOUT 900
                     ENVIRONMENT "${SKYTRACK_TEST_ENVIRONMENT}")

# The public edge-case suite (scenarios/edge/, one event kind each), its own baseline; about
# 30 s for all 15 scenarios and every configuration at 640 x 360. Rewrite on purpose with
#   skytrack regress --update --width 640 --height 360 \
#     --baseline tests/scenarios/edge_baseline.json scenarios/edge/*.yaml
file(GLOB SKYTRACK_EDGE_SCENARIOS CONFIGURE_DEPENDS ${SKYTRACK_SCENARIOS_DIR}/edge/*.yaml)
add_test(NAME scenario_regression_edge
  COMMAND skytrack regress --baseline ${CMAKE_CURRENT_SOURCE_DIR}/edge_baseline.json
          --out ${CMAKE_CURRENT_BINARY_DIR}/runs_edge ${SKYTRACK_EDGE_SCENARIOS})
set_tests_properties(scenario_regression_edge PROPERTIES TIMEOUT 600
                     ENVIRONMENT "${SKYTRACK_TEST_ENVIRONMENT}")

# Each edge scenario validates, says what it tests, is short and shows the event it isolates.
skytrack_add_test(test_scenarios_edge SOURCES edge_events_test.cc
  LIBS skytrack_sim skytrack_scenario skytrack_core)

# The closed-loop scenarios (scenarios/closed_loop/, gimbal mode track: each configuration
# steers its own camera, docs/closed_loop.md), their own baseline with the loop's time on
# target beside the scores, over seeds 1-3 (one run cannot hold a figure: the loop amplifies any
# difference), and the README's time on target held by its floors (floors.json).
# Rewrite on purpose with
#   skytrack regress --update --seeds 1-3 --width 640 --height 360 --floors tests/scenarios/floors.json \
#     --baseline tests/scenarios/closed_loop_baseline.json scenarios/closed_loop/*.yaml
file(GLOB SKYTRACK_CLOSED_LOOP_SCENARIOS CONFIGURE_DEPENDS ${SKYTRACK_SCENARIOS_DIR}/closed_loop/*.yaml)
add_test(NAME scenario_regression_closed_loop
  COMMAND skytrack regress --baseline ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop_baseline.json
          --floors ${CMAKE_CURRENT_SOURCE_DIR}/floors.json --out ${CMAKE_CURRENT_BINARY_DIR}/runs_closed_loop ${SKYTRACK_CLOSED_LOOP_SCENARIOS})
set_tests_properties(scenario_regression_closed_loop PROPERTIES TIMEOUT 900
                     ENVIRONMENT "${SKYTRACK_TEST_ENVIRONMENT}")

# The breaking points the README states (floors.json, breaking_points): each family's search
# (IDSW<=0 on seeds 1-3 at 640 x 360, as the README's commands), failing when a configuration
# keeps its identity only up to less than its floor. About 2 min each.
foreach(family walker_gap wall_crossing)
  if(family STREQUAL "walker_gap")
    set(parameter gap_frames)
  else()
    set(parameter wall_length_m)
  endif()
  # A search resumes from the samples already in its folder: start from an empty one, so the
  # code under test computes every probe.
  add_test(NAME breaking_points_${family}_clean
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/search_${family})
  set_tests_properties(breaking_points_${family}_clean PROPERTIES FIXTURES_SETUP search_${family})
  add_test(NAME breaking_points_${family}
    COMMAND skytrack sweep ${SKYTRACK_SCENARIOS_DIR}/families/${family}.yaml --search ${parameter}
            --jobs 2 --quiet --floors ${CMAKE_CURRENT_SOURCE_DIR}/floors.json
            --out ${CMAKE_CURRENT_BINARY_DIR}/search_${family})
  set_tests_properties(breaking_points_${family} PROPERTIES TIMEOUT 900
                       FIXTURES_REQUIRED search_${family}
                       ENVIRONMENT "${SKYTRACK_TEST_ENVIRONMENT}")
endforeach()
