#pragma once
// One sequence prepared for scoring: ids relabelled to 0..n-1, rows grouped by frame, the IoU of
// every overlapping ground-truth/tracker pair per frame. Built once, read by every metric.
#include <string>
#include <vector>

#include "core/types.h"
#include "core/assignment.h"

namespace skytrack::eval {

// Intersection over union exactly as TrackEval computes it (box corners x0 + w, y0 + h first,
// areas from the corners; an empty box or empty union gives 0), so that thresholds at 0.5 fall on
// the same side as in the reference tool.
double TrackEvalIoU(const BoundingBox& a, const BoundingBox& b);

// A nonzero IoU between gt row `g` and tracker row `t` of one frame (frame-local indices).
struct Overlap {
  int g = 0, t = 0;
  double iou = 0;
};

// The rows of one frame, in file order. gt_ids/tracker_ids hold relabelled ids.
struct FrameData {
  int frame = 0;  // frame number in the files (1-based)
  std::vector<int> gt_ids;
  std::vector<int> tracker_ids;
  std::vector<Overlap> overlaps;  // sorted by (g, t); pairs with IoU 0 are left out

  // The gt_ids.size() x tracker_ids.size() IoU matrix.
  void Similarity(Matrix* out) const;
};

// A whole sequence: the frames that have rows (before non-target removal), in frame order.
// Frames without any row are left out; no metric depends on them (TrackEval skips them too).
struct SequenceData {
  std::string name;
  std::vector<FrameData> frames;
  int last_frame = 0;  // largest frame number in either input
  int num_gt_ids = 0, num_tracker_ids = 0;
  long num_gt_dets = 0, num_tracker_dets = 0;
  std::vector<int> gt_original_ids, tracker_original_ids;  // relabelled -> file id
  long dropped_gt_rows = 0;       // rows with consider == false
  long dropped_tracker_rows = 0;  // tracker rows matched to them
};

// Builds the scoring view of one sequence.
//  - Ground-truth rows with consider == false are not targets. In each frame the tracker boxes are
//    matched one-to-one to all ground-truth boxes of that frame (Hungarian on IoU, pairs with
//    IoU >= 0.5); tracker boxes whose match is such a non-target are dropped, then the non-target
//    rows are dropped. (TrackEval's distractor preprocessing, with `consider == false` standing in
//    for its distractor classes; no class filtering.)
//  - Ids are relabelled to 0..n-1 in increasing order of the file's id, separately for ground
//    truth and tracker, counting only ids left after the step above.
//  - Frames are those with at least one row in either input, in increasing order.
// An id that occurs twice in one frame, a non-finite box, a negative width or height or a frame
// below 1 is an InputError naming gt_source / tracks_source, the frame and the id.
SequenceData PrepareSequence(const std::string& name, const std::vector<GroundTruthBox>& gt,
                             const std::vector<TrackBox>& tracks, const std::string& gt_source,
                             const std::string& tracks_source);

}  // namespace skytrack::eval
