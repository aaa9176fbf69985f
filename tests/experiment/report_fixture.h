#pragma once
// A run report with one configuration whose tracks are the ground truth itself (every score 1)
// or nothing at all (every score 0): the hand-made report of the experiment tests.
#include "eval/evaluate.h"
#include "experiment/experiment.h"

namespace skytrack::experiment::testing {

inline RunReport MakeReport(bool perfect) {
  eval::SequenceInput in;
  in.name = "cfg";
  for (int f = 1; f <= 20; ++f) {
    in.gt.push_back({f, 1, {10.0 + f, 20, 30, 60}, true, 1, 1.0});
    in.gt.push_back({f, 2, {200.0 - f, 40, 30, 60}, true, 1, 1.0});
    if (perfect) {
      in.tracks.push_back({f, 7, {10.0 + f, 20, 30, 60}, 1});
      in.tracks.push_back({f, 8, {200.0 - f, 40, 30, 60}, 1});
    }
  }
  RunReport r;
  r.scenario_name = "toy";
  ConfigurationResult c;
  c.configuration = "greedy-ekf";
  c.metrics = eval::EvaluateSequence(in);
  r.results.push_back(c);
  return r;
}

}  // namespace skytrack::experiment::testing
