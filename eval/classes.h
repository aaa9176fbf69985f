#pragma once
// Per-class scores: each class evaluated on its own (TrackEval's class-wise evaluation, as for
// KITTI), beside the class-agnostic scores of evaluate.h. Definitions: docs/metrics.md
// "Per-class scores".
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/evaluate.h"
#include "eval/results.h"

namespace skytrack::eval {

// "pedestrian" (1), "person_on_vehicle" (2), "car" (3) as in MOT17 and TrackEval; "class_N" else.
std::string ClassName(int class_id);

// Every class of the sequence: the classes of the target gt rows (consider 1) and of the tracker
// rows. Class c is scored by EvaluateSequence on the gt rows of class c plus every non-target gt
// row (so that tracker boxes on non-targets are removed as in the combined score), against the
// tracker rows whose class is c. Tracker rows without a class (class_id < 1) are in no class.
// When the tracker file has rows but none of them has a class, nothing is scored
// (tracks_have_classes false). Metrics are named "NAME/CLASS". Throws as EvaluateSequence.
PerClassMetrics EvaluateClasses(const SequenceInput& input);

// The OVERALL per-class scores: for each class, CombineSequences over the parts that have it
// (named "NAME/CLASS"). Only when every part has per-class scores (tracks_have_classes);
// otherwise the result has none.
PerClassMetrics CombineClasses(const std::vector<const PerClassMetrics*>& parts,
                               const std::string& name = "OVERALL");

// {"tracks_have_classes": B, "unclassified_tracker_rows": N,
//  "classes": {CLASS_NAME: {"class_id": C, every metric of MetricsToJson}}}.
nlohmann::json PerClassToJson(const PerClassMetrics& m);

}  // namespace skytrack::eval
