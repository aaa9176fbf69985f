#include "eval/hota.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace skytrack::eval {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Ratios that depend only on the counts and AssA (TrackEval's _compute_final_fields).
void ComputeFinalFields(HotaResult* r) {
  for (int a = 0; a < kNumAlphas; ++a) {
    const double tp = static_cast<double>(r->tp[a]);
    const double fn = static_cast<double>(r->fn[a]);
    const double fp = static_cast<double>(r->fp[a]);
    r->det_re[a] = tp / std::max(1.0, tp + fn);
    r->det_pr[a] = tp / std::max(1.0, tp + fp);
    r->det_a[a] = tp / std::max(1.0, tp + fn + fp);
    r->hota[a] = std::sqrt(r->det_a[a] * r->ass_a[a]);
  }
}

// Statistics of one (gt id, tracker id) pair that overlapped somewhere in the sequence.
struct PairStats {
  int g = 0, t = 0;
  double potential = 0;   // sum of sim_iou over frames
  double alignment = 0;   // global alignment score A(g, t)
  std::array<long, kNumAlphas> matches{};
};

}  // namespace

std::array<double, kNumAlphas> HotaAlphas() {
  std::array<double, kNumAlphas> a{};
  // numpy's arange fills start + i * step.
  for (int i = 0; i < kNumAlphas; ++i) a[i] = 0.05 + i * 0.05;
  return a;
}

double HotaResult::Mean(const AlphaArray& a) {
  double s = 0;
  for (double x : a) s += x;
  return s / kNumAlphas;
}

HotaResult ComputeHota(const SequenceData& seq) {
  HotaResult res;
  // Empty sides: every row is a miss (or a false positive); TrackEval returns before final fields.
  if (seq.num_tracker_dets == 0) {
    res.fn.fill(seq.num_gt_dets);
    res.loc_a.fill(1.0);
    return res;
  }
  if (seq.num_gt_dets == 0) {
    res.fp.fill(seq.num_tracker_dets);
    res.loc_a.fill(1.0);
    return res;
  }
  const auto alphas = HotaAlphas();

  // Pass 1: accumulate the potential matches of every overlapping id pair.
  std::vector<PairStats> pairs;
  std::unordered_map<std::uint64_t, int> pair_index;
  const auto key = [&](int g, int t) {
    return static_cast<std::uint64_t>(g) * static_cast<std::uint64_t>(seq.num_tracker_ids) +
           static_cast<std::uint64_t>(t);
  };
  std::vector<double> gt_count(seq.num_gt_ids, 0.0), tr_count(seq.num_tracker_ids, 0.0);
  std::vector<double> row_sum, col_sum;
  for (const FrameData& fr : seq.frames) {
    const size_t ng = fr.gt_ids.size(), nt = fr.tracker_ids.size();
    row_sum.assign(ng, 0.0);
    col_sum.assign(nt, 0.0);
    for (const Overlap& o : fr.overlaps) {
      row_sum[o.g] += o.iou;
      col_sum[o.t] += o.iou;
    }
    for (const Overlap& o : fr.overlaps) {
      const double denom = col_sum[o.t] + row_sum[o.g] - o.iou;
      if (!(denom > 0 + kEps)) continue;
      const int g = fr.gt_ids[o.g], t = fr.tracker_ids[o.t];
      auto [it, inserted] = pair_index.emplace(key(g, t), static_cast<int>(pairs.size()));
      if (inserted) pairs.push_back(PairStats{g, t, 0.0, 0.0, {}});
      pairs[it->second].potential += o.iou / denom;
    }
    for (int g : fr.gt_ids) gt_count[g] += 1;
    for (int t : fr.tracker_ids) tr_count[t] += 1;
  }
  for (PairStats& p : pairs)
    p.alignment = p.potential / (gt_count[p.g] + tr_count[p.t] - p.potential);

  // Pass 2: one assignment per frame on alignment x IoU, thresholded per alpha.
  Matrix score, sim;
  std::vector<int> pair_of_overlap;
  AlphaArray loc_sum{};
  for (const FrameData& fr : seq.frames) {
    const int ng = static_cast<int>(fr.gt_ids.size()), nt = static_cast<int>(fr.tracker_ids.size());
    if (ng == 0 || nt == 0) {
      for (int a = 0; a < kNumAlphas; ++a) {
        res.fp[a] += nt;
        res.fn[a] += ng;
      }
      continue;
    }
    fr.Similarity(&sim);
    score = Matrix(ng, nt);
    for (const Overlap& o : fr.overlaps) {
      auto it = pair_index.find(key(fr.gt_ids[o.g], fr.tracker_ids[o.t]));
      if (it != pair_index.end()) score(o.g, o.t) = pairs[it->second].alignment * o.iou;
    }
    const Assignment asg = SolveMaxWeight(score);
    for (int a = 0; a < kNumAlphas; ++a) {
      long num_matches = 0;
      double frame_loc = 0;  // summed per frame first, as TrackEval does
      for (int i = 0; i < ng; ++i) {
        const int j = asg.col_of_row[i];
        if (j < 0 || !(sim(i, j) >= alphas[a] - kEps)) continue;
        ++num_matches;
        frame_loc += sim(i, j);
        // A TP has IoU > 0, so its pair was recorded in pass 1.
        pairs[pair_index.at(key(fr.gt_ids[i], fr.tracker_ids[j]))].matches[a] += 1;
      }
      if (num_matches > 0) loc_sum[a] += frame_loc;
      res.tp[a] += num_matches;
      res.fn[a] += ng - num_matches;
      res.fp[a] += nt - num_matches;
    }
  }

  // Association scores per alpha from the per-pair match counts.
  for (int a = 0; a < kNumAlphas; ++a) {
    double ass_a = 0, ass_re = 0, ass_pr = 0;
    for (const PairStats& p : pairs) {
      const double m = static_cast<double>(p.matches[a]);
      if (m == 0) continue;
      ass_a += m * (m / std::max(1.0, gt_count[p.g] + tr_count[p.t] - m));
      ass_re += m * (m / std::max(1.0, gt_count[p.g]));
      ass_pr += m * (m / std::max(1.0, tr_count[p.t]));
    }
    const double tp = std::max(1.0, static_cast<double>(res.tp[a]));
    res.ass_a[a] = ass_a / tp;
    res.ass_re[a] = ass_re / tp;
    res.ass_pr[a] = ass_pr / tp;
    res.loc_a[a] = std::max(1e-10, loc_sum[a]) / std::max(1e-10, static_cast<double>(res.tp[a]));
  }
  ComputeFinalFields(&res);
  return res;
}

HotaResult CombineHota(const std::vector<const HotaResult*>& parts) {
  HotaResult res;
  for (const HotaResult* p : parts)
    for (int a = 0; a < kNumAlphas; ++a) {
      res.tp[a] += p->tp[a];
      res.fn[a] += p->fn[a];
      res.fp[a] += p->fp[a];
    }
  for (int a = 0; a < kNumAlphas; ++a) {
    double ass_a = 0, ass_re = 0, ass_pr = 0, loc = 0;
    for (const HotaResult* p : parts) {
      const double w = static_cast<double>(p->tp[a]);
      ass_a += p->ass_a[a] * w;
      ass_re += p->ass_re[a] * w;
      ass_pr += p->ass_pr[a] * w;
      loc += p->loc_a[a] * w;
    }
    const double tp = static_cast<double>(res.tp[a]);
    res.ass_a[a] = ass_a / std::max(1.0, tp);
    res.ass_re[a] = ass_re / std::max(1.0, tp);
    res.ass_pr[a] = ass_pr / std::max(1.0, tp);
    res.loc_a[a] = std::max(1e-10, loc) / std::max(1e-10, tp);
  }
  ComputeFinalFields(&res);
  return res;
}

}  // namespace skytrack::eval
