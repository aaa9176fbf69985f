#include "eval/identity.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace skytrack::eval {
namespace {

constexpr double kThreshold = 0.5;

void ComputeFinalFields(IdentityResult* r) {
  const double tp = static_cast<double>(r->idtp), fn = static_cast<double>(r->idfn);
  const double fp = static_cast<double>(r->idfp);
  r->idr = tp / std::max(1.0, tp + fn);
  r->idp = tp / std::max(1.0, tp + fp);
  r->idf1 = tp / std::max(1.0, tp + 0.5 * fp + 0.5 * fn);
}

}  // namespace

IdentityResult ComputeIdentity(const SequenceData& seq) {
  IdentityResult res;
  if (seq.num_tracker_dets == 0) {
    res.idfn = seq.num_gt_dets;
    return res;
  }
  if (seq.num_gt_dets == 0) {
    res.idfp = seq.num_tracker_dets;
    return res;
  }
  // Frames in which each id pair overlaps enough; ordered map keeps the output deterministic.
  std::map<std::pair<int, int>, long> count;
  for (const FrameData& fr : seq.frames)
    for (const Overlap& o : fr.overlaps)
      if (o.iou >= kThreshold) ++count[{fr.gt_ids[o.g], fr.tracker_ids[o.t]}];

  // Assignment over the ids that take part in some pair (others cannot add to IDTP).
  std::map<int, int> row_of, col_of;
  for (const auto& [pair, n] : count) {
    row_of.emplace(pair.first, 0);
    col_of.emplace(pair.second, 0);
  }
  int k = 0;
  for (auto& [id, r] : row_of) r = k++;
  k = 0;
  for (auto& [id, c] : col_of) c = k++;
  Matrix w(static_cast<int>(row_of.size()), static_cast<int>(col_of.size()));
  for (const auto& [pair, n] : count) w(row_of[pair.first], col_of[pair.second]) = static_cast<double>(n);
  const Assignment asg = SolveMaxWeight(w);
  long idtp = 0;
  for (int r = 0; r < w.rows; ++r)
    if (asg.col_of_row[r] >= 0) idtp += std::lround(w(r, asg.col_of_row[r]));
  res.idtp = idtp;
  res.idfn = seq.num_gt_dets - idtp;
  res.idfp = seq.num_tracker_dets - idtp;
  ComputeFinalFields(&res);
  return res;
}

IdentityResult CombineIdentity(const std::vector<const IdentityResult*>& parts) {
  IdentityResult res;
  for (const IdentityResult* p : parts) {
    res.idtp += p->idtp;
    res.idfn += p->idfn;
    res.idfp += p->idfp;
  }
  ComputeFinalFields(&res);
  return res;
}

}  // namespace skytrack::eval
