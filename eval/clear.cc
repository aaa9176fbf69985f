#include "eval/clear.h"

#include <algorithm>
#include <limits>

namespace skytrack::eval {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kThreshold = 0.5;

void ComputeFinalFields(ClearResult* r) {
  const double tp = static_cast<double>(r->tp), fn = static_cast<double>(r->fn);
  const double fp = static_cast<double>(r->fp), idsw = static_cast<double>(r->idsw);
  r->moda = (tp - fp) / std::max(1.0, tp + fn);
  r->mota = (tp - fp - idsw) / std::max(1.0, tp + fn);
  r->motp = r->motp_sum / std::max(1.0, tp);
}

}  // namespace

ClearResult ComputeClear(const SequenceData& seq, ClearMatching* matching) {
  ClearResult res;
  if (matching) {
    matching->tracker_of_gt.resize(seq.frames.size());
    for (size_t f = 0; f < seq.frames.size(); ++f)
      matching->tracker_of_gt[f].assign(seq.frames[f].gt_ids.size(), -1);
  }
  if (seq.num_tracker_dets == 0) {
    res.fn = seq.num_gt_dets;
    res.ml = seq.num_gt_ids;
    return res;
  }
  if (seq.num_gt_dets == 0) {
    res.fp = seq.num_tracker_dets;
    return res;
  }
  const int num_gt = seq.num_gt_ids;
  std::vector<long> gt_count(num_gt, 0), gt_matched(num_gt, 0), gt_frag(num_gt, 0);
  // -1 stands for TrackEval's NaN: "no tracker id".
  std::vector<int> prev_tracker(num_gt, -1);           // last match ever (for IDSW)
  std::vector<int> prev_timestep_tracker(num_gt, -1);  // match in the previous scored frame
  std::vector<char> was_tracked(num_gt, 0);
  Matrix sim, score;
  for (size_t fi = 0; fi < seq.frames.size(); ++fi) {
    const FrameData& fr = seq.frames[fi];
    const int ng = static_cast<int>(fr.gt_ids.size()), nt = static_cast<int>(fr.tracker_ids.size());
    if (ng == 0) {
      res.fp += nt;
      continue;
    }
    if (nt == 0) {
      res.fn += ng;
      for (int g : fr.gt_ids) ++gt_count[g];
      continue;
    }
    // Continuing the previous frame's match outweighs any IoU; pairs under threshold score 0.
    fr.Similarity(&sim);
    score = Matrix(ng, nt);
    for (int i = 0; i < ng; ++i) {
      const int prev = prev_timestep_tracker[fr.gt_ids[i]];
      for (int j = 0; j < nt; ++j) {
        const double s = sim(i, j);
        if (s < kThreshold - kEps) continue;
        score(i, j) = (fr.tracker_ids[j] == prev ? 1000.0 : 0.0) + s;
      }
    }
    const Assignment asg = SolveMaxWeight(score);
    std::vector<int> matched_gt, matched_tr;
    double frame_iou = 0;
    for (int i = 0; i < ng; ++i) {
      const int j = asg.col_of_row[i];
      if (j < 0 || !(score(i, j) > 0 + kEps)) continue;
      matched_gt.push_back(fr.gt_ids[i]);
      matched_tr.push_back(fr.tracker_ids[j]);
      frame_iou += sim(i, j);
      if (matching) matching->tracker_of_gt[fi][i] = fr.tracker_ids[j];
    }
    const size_t nm = matched_gt.size();
    for (size_t m = 0; m < nm; ++m) {
      const int prev = prev_tracker[matched_gt[m]];
      if (prev >= 0 && prev != matched_tr[m]) ++res.idsw;
    }
    for (int g : fr.gt_ids) ++gt_count[g];
    for (int g : matched_gt) ++gt_matched[g];
    // Frag counts each start of a tracked run: not tracked in the previous frame, tracked now.
    for (int g = 0; g < num_gt; ++g) was_tracked[g] = prev_timestep_tracker[g] >= 0;
    std::fill(prev_timestep_tracker.begin(), prev_timestep_tracker.end(), -1);
    for (size_t m = 0; m < nm; ++m) {
      prev_tracker[matched_gt[m]] = matched_tr[m];
      prev_timestep_tracker[matched_gt[m]] = matched_tr[m];
    }
    for (int g : matched_gt)
      if (!was_tracked[g]) ++gt_frag[g];
    res.tp += static_cast<long>(nm);
    res.fn += ng - static_cast<long>(nm);
    res.fp += nt - static_cast<long>(nm);
    if (nm > 0) res.motp_sum += frame_iou;
  }
  for (int g = 0; g < num_gt; ++g) {
    if (gt_count[g] == 0) continue;
    const double ratio = static_cast<double>(gt_matched[g]) / static_cast<double>(gt_count[g]);
    if (ratio > 0.8) {
      ++res.mt;
    } else if (ratio >= 0.2) {
      ++res.pt;
    }
    if (gt_frag[g] > 0) res.frag += gt_frag[g] - 1;
  }
  res.ml = num_gt - res.mt - res.pt;
  ComputeFinalFields(&res);
  return res;
}

ClearResult CombineClear(const std::vector<const ClearResult*>& parts) {
  ClearResult res;
  for (const ClearResult* p : parts) {
    res.tp += p->tp;
    res.fn += p->fn;
    res.fp += p->fp;
    res.idsw += p->idsw;
    res.frag += p->frag;
    res.mt += p->mt;
    res.pt += p->pt;
    res.ml += p->ml;
    res.motp_sum += p->motp_sum;
  }
  ComputeFinalFields(&res);
  return res;
}

}  // namespace skytrack::eval
