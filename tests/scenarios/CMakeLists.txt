# Scenario regression: both scenarios end to end (simulate, every tracker configuration,
# evaluate) at the baseline's reduced resolution; fails when a score falls more than the
# baseline's margin below its committed value. Rewrite the baseline on purpose with
#   skytrack regress --update --width 640 --height 360 --baseline tests/scenarios/baseline.json \
#     scenarios/three_walkers_field.yaml scenarios/two_runners_road.yaml
add_test(NAME scenario_regression
  COMMAND skytrack regress --baseline ${CMAKE_CURRENT_SOURCE_DIR}/baseline.json
          --out ${CMAKE_CURRENT_BINARY_DIR}/runs
          ${SKYTRACK_SCENARIOS_DIR}/three_walkers_field.yaml
          ${SKYTRACK_SCENARIOS_DIR}/two_runners_road.yaml)
set_tests_properties(scenario_regression PROPERTIES TIMEOUT 900
                     ENVIRONMENT "${SKYTRACK_TEST_ENVIRONMENT}")
