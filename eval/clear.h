#pragma once
// CLEAR MOT: MOTA, MOTP, MODA, TP, FN, FP, IDSW, Frag, MT, PT, ML.
#include <vector>

#include "eval/results.h"
#include "eval/sequence.h"

namespace skytrack::eval {

// The CLEAR matching of a sequence: for each frame of SequenceData::frames, the (relabelled)
// tracker id matched to each gt row, aligned with FrameData::gt_ids; -1 where the row is
// unmatched (every row of a frame without tracker boxes, every row when the tracker file is empty).
struct ClearMatching {
  std::vector<std::vector<int>> tracker_of_gt;
};

// K. Bernardin and R. Stiefelhagen, "Evaluating Multiple Object Tracking Performance: The CLEAR
// MOT Metrics", EURASIP JIVP 2008; algorithm of TrackEval's metrics/clear.py:
//  - per frame, Hungarian maximising 1000 * [tracker id continues the gt id's match of the
//    previous frame] + IoU over pairs with IoU >= 0.5 - eps; matches with score > eps count as TP;
//  - IDSW: a matched gt id whose last matched tracker id (any number of frames back) differs;
//  - Frag: per gt id, (number of starts of a tracked run) - 1, summed over ids with a run;
//  - MT: tracked in > 80 % of its frames (strictly), PT: >= 20 % and not MT, ML: the rest;
//  - MOTA = (TP - FP - IDSW) / max(1, TP + FN), MODA = (TP - FP) / max(1, TP + FN),
//    MOTP = sum IoU of TP / max(1, TP).
// A frame without tracker boxes or without gt boxes leaves the previous-frame match state as it
// was. An empty tracker sequence gives FN = all rows, ML = all ids, ratios 0; an empty gt
// sequence gives FP = all rows and ratios 0 (TrackEval's early returns).
// `matching`, when given, receives the per-frame matching the counts come from (what the per-event
// scorecard reads, scorecard.h).
ClearResult ComputeClear(const SequenceData& seq, ClearMatching* matching = nullptr);

// Sums the counts and the IoU sum, then recomputes MOTA, MOTP, MODA.
ClearResult CombineClear(const std::vector<const ClearResult*>& parts);

}  // namespace skytrack::eval
