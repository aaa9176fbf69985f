#pragma once
// Small inline fixtures for the metric tests: 10 x 10 gt boxes and tracker boxes with chosen IoU.
#include <vector>

#include "core/types.h"
#include "eval/evaluate.h"

namespace skytrack::eval::testing {

// A 10 x 10 ground-truth box at x = x0_px.
inline GroundTruthBox Gt(int frame, int id, double x0_px, bool consider = true) {
  GroundTruthBox g;
  g.frame = frame;
  g.id = id;
  g.box = {x0_px, 0, 10, 10};
  g.consider = consider;
  return g;
}

// A tracker box inside the gt box at x0_px with IoU = iou (height 10 * iou, same top-left).
inline TrackBox Tr(int frame, int id, double x0_px, double iou) {
  TrackBox t;
  t.frame = frame;
  t.id = id;
  t.box = {x0_px, 0, 10, 10 * iou};
  return t;
}

// All metrics of one hand-made sequence (errors name "gt.txt" / "tracks.txt").
inline SequenceMetrics Evaluate(const std::vector<GroundTruthBox>& gt,
                                const std::vector<TrackBox>& tr) {
  SequenceInput in;
  in.name = "case";
  in.gt = gt;
  in.tracks = tr;
  in.gt_source = "gt.txt";
  in.tracks_source = "tracks.txt";
  return EvaluateSequence(in);
}

}  // namespace skytrack::eval::testing
