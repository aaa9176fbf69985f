#include "eval/sequence.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "core/error.h"

namespace skytrack::eval {
namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();
}  // namespace

double TrackEvalIoU(const BoundingBox& a, const BoundingBox& b) {
  // Same operation order as TrackEval's _calculate_box_ious (xywh -> x0y0x1y1 first).
  const double ax1 = a.x_px + a.w_px, ay1 = a.y_px + a.h_px;
  const double bx1 = b.x_px + b.w_px, by1 = b.y_px + b.h_px;
  const double iw = std::max(std::min(ax1, bx1) - std::max(a.x_px, b.x_px), 0.0);
  const double ih = std::max(std::min(ay1, by1) - std::max(a.y_px, b.y_px), 0.0);
  double inter = iw * ih;
  const double area_a = (ax1 - a.x_px) * (ay1 - a.y_px);
  const double area_b = (bx1 - b.x_px) * (by1 - b.y_px);
  double uni = area_a + area_b - inter;
  if (area_a <= kEps || area_b <= kEps || uni <= kEps) inter = 0;
  if (uni <= kEps) uni = 1;
  return inter / uni;
}

void FrameData::Similarity(Matrix* out) const {
  const int r = static_cast<int>(gt_ids.size()), c = static_cast<int>(tracker_ids.size());
  out->rows = r;
  out->cols = c;
  out->data.assign(static_cast<size_t>(r) * c, 0.0);
  for (const Overlap& o : overlaps) (*out)(o.g, o.t) = o.iou;
}

namespace {

// Frame-local rows before relabelling.
struct RawFrame {
  std::vector<const GroundTruthBox*> gt;
  std::vector<const TrackBox*> tr;
};

// Rows built in code (not read by core/mot_io.h) get the same checks as the readers apply.
void CheckBox(const BoundingBox& b, int frame, int id, const std::string& source) {
  const auto where = [&] { return "frame " + std::to_string(frame) + ": id " + std::to_string(id) + ": "; };
  if (!std::isfinite(b.x_px) || !std::isfinite(b.y_px) || !std::isfinite(b.w_px) || !std::isfinite(b.h_px))
    throw InputError(source, where() + "box coordinates must be finite");
  if (b.w_px < 0 || b.h_px < 0) throw InputError(source, where() + "width and height must be >= 0");
  if (frame < 1) throw InputError(source, where() + "frame must be >= 1");
}

void CheckUniqueIds(const std::vector<int>& ids, int frame, const std::string& source) {
  std::set<int> seen;
  for (int id : ids)
    if (!seen.insert(id).second)
      throw InputError(source, "frame " + std::to_string(frame) + ": id " + std::to_string(id) +
                                   " appears more than once in the frame (ids must be unique per frame)");
}

}  // namespace

SequenceData PrepareSequence(const std::string& name, const std::vector<GroundTruthBox>& gt,
                             const std::vector<TrackBox>& tracks, const std::string& gt_source,
                             const std::string& tracks_source) {
  SequenceData seq;
  seq.name = name;
  // Only frames with rows are kept (in frame order): an empty frame changes no metric, and a
  // sparse file with a huge frame number must not allocate per absent frame.
  std::map<int, RawFrame> by_frame;
  for (const auto& g : gt) {
    CheckBox(g.box, g.frame, g.id, gt_source);
    by_frame[g.frame].gt.push_back(&g);
  }
  for (const auto& t : tracks) {
    CheckBox(t.box, t.frame, t.id, tracks_source);
    by_frame[t.frame].tr.push_back(&t);
  }
  seq.last_frame = by_frame.empty() ? 0 : by_frame.rbegin()->first;
  std::vector<RawFrame> raw;
  std::vector<int> frame_numbers;
  raw.reserve(by_frame.size());
  for (auto& [frame, rows] : by_frame) {
    frame_numbers.push_back(frame);
    raw.push_back(std::move(rows));
  }
  const int num_frames = static_cast<int>(raw.size());

  // Per frame: uniqueness checks, then drop non-targets and the tracker boxes matched to them.
  Matrix sim;
  for (int f = 0; f < num_frames; ++f) {
    RawFrame& fr = raw[f];
    {
      std::vector<int> ids;
      for (auto* g : fr.gt) ids.push_back(g->id);
      CheckUniqueIds(ids, frame_numbers[f], gt_source);
      ids.clear();
      for (auto* t : fr.tr) ids.push_back(t->id);
      CheckUniqueIds(ids, frame_numbers[f], tracks_source);
    }
    const bool any_non_target =
        std::any_of(fr.gt.begin(), fr.gt.end(), [](const GroundTruthBox* g) { return !g->consider; });
    if (!any_non_target) continue;
    if (!fr.tr.empty()) {
      const int ng = static_cast<int>(fr.gt.size()), nt = static_cast<int>(fr.tr.size());
      sim = Matrix(ng, nt);
      for (int i = 0; i < ng; ++i)
        for (int j = 0; j < nt; ++j) {
          const double iou = TrackEvalIoU(fr.gt[i]->box, fr.tr[j]->box);
          sim(i, j) = iou < 0.5 - kEps ? 0.0 : iou;
        }
      const Assignment a = SolveMaxWeight(sim);
      std::vector<char> drop(nt, 0);
      for (int i = 0; i < ng; ++i) {
        const int j = a.col_of_row[i];
        if (j >= 0 && sim(i, j) > kEps && !fr.gt[i]->consider) drop[j] = 1;
      }
      std::vector<const TrackBox*> kept;
      for (int j = 0; j < nt; ++j) {
        if (drop[j]) {
          ++seq.dropped_tracker_rows;
        } else {
          kept.push_back(fr.tr[j]);
        }
      }
      fr.tr.swap(kept);
    }
    std::vector<const GroundTruthBox*> targets;
    for (auto* g : fr.gt) {
      if (g->consider) {
        targets.push_back(g);
      } else {
        ++seq.dropped_gt_rows;
      }
    }
    fr.gt.swap(targets);
  }

  // Relabel the ids that remain, in increasing order of the file's id.
  std::map<int, int> gt_map, tr_map;
  for (const auto& fr : raw) {
    for (auto* g : fr.gt) gt_map.emplace(g->id, 0);
    for (auto* t : fr.tr) tr_map.emplace(t->id, 0);
  }
  for (auto& [id, idx] : gt_map) {
    idx = static_cast<int>(seq.gt_original_ids.size());
    seq.gt_original_ids.push_back(id);
  }
  for (auto& [id, idx] : tr_map) {
    idx = static_cast<int>(seq.tracker_original_ids.size());
    seq.tracker_original_ids.push_back(id);
  }
  seq.num_gt_ids = static_cast<int>(gt_map.size());
  seq.num_tracker_ids = static_cast<int>(tr_map.size());

  // Frame data with the overlaps of every pair.
  seq.frames.resize(num_frames);
  for (int f = 0; f < num_frames; ++f) {
    const RawFrame& fr = raw[f];
    FrameData& out = seq.frames[f];
    out.frame = frame_numbers[f];
    for (auto* g : fr.gt) out.gt_ids.push_back(gt_map.at(g->id));
    for (auto* t : fr.tr) out.tracker_ids.push_back(tr_map.at(t->id));
    seq.num_gt_dets += static_cast<long>(fr.gt.size());
    seq.num_tracker_dets += static_cast<long>(fr.tr.size());
    for (int i = 0; i < static_cast<int>(fr.gt.size()); ++i)
      for (int j = 0; j < static_cast<int>(fr.tr.size()); ++j) {
        const double iou = TrackEvalIoU(fr.gt[i]->box, fr.tr[j]->box);
        if (iou != 0.0) out.overlaps.push_back({i, j, iou});
      }
  }
  return seq;
}

}  // namespace skytrack::eval
