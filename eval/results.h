#pragma once
// Value types of the evaluation: per-sequence (or combined) results of each metric family.
// Counts are integers stored as long; ratios are fractions in [0, 1] (MOTA and MODA can be < 0).
#include <array>
#include <string>
#include <vector>

namespace skytrack::eval {

// The 19 HOTA localisation thresholds alpha = 0.05, 0.10, ..., 0.95, computed as TrackEval's
// np.arange(0.05, 0.99, 0.05) does (0.05 + a * 0.05 in double arithmetic).
constexpr int kNumAlphas = 19;
std::array<double, kNumAlphas> HotaAlphas();

using AlphaArray = std::array<double, kNumAlphas>;

// HOTA family (Luiten et al., IJCV 2021), TrackEval's hota.py. Arrays are per alpha; the scalar
// accessors are means over the 19 alphas.
struct HotaResult {
  std::array<long, kNumAlphas> tp{}, fn{}, fp{};
  AlphaArray hota{}, det_a{}, ass_a{}, loc_a{}, det_re{}, det_pr{}, ass_re{}, ass_pr{};

  static double Mean(const AlphaArray& a);
  double HOTA() const { return Mean(hota); }
  double DetA() const { return Mean(det_a); }
  double AssA() const { return Mean(ass_a); }
  double LocA() const { return Mean(loc_a); }
  double DetRe() const { return Mean(det_re); }
  double DetPr() const { return Mean(det_pr); }
  double AssRe() const { return Mean(ass_re); }
  double AssPr() const { return Mean(ass_pr); }
};

// CLEAR MOT (Bernardin and Stiefelhagen 2008), TrackEval's clear.py. MOTP is the mean IoU of the
// matched pairs.
struct ClearResult {
  long tp = 0, fn = 0, fp = 0, idsw = 0, frag = 0, mt = 0, pt = 0, ml = 0;
  double motp_sum = 0;  // sum of IoU over matches (combines by summing)
  double mota = 0, motp = 0, moda = 0;
};

// Identity metrics (Ristani et al. 2016), TrackEval's identity.py.
struct IdentityResult {
  long idtp = 0, idfn = 0, idfp = 0;
  double idf1 = 0, idp = 0, idr = 0;
};

// Per-frame credits of one ground-truth track for EAO: phi(k), k = 1..L, for both id rules.
struct EaoCredits {
  std::vector<double> ouid, auid;
};

// Expected average overlap (docs/metrics.md), both id rules. The interval [n_lo, n_hi] is shared.
// curve_*[N - 1] = Phi(N) for N = 1..max L.
struct EaoResult {
  double eao_ouid = 0, eao_auid = 0;
  int n_lo = 0, n_hi = 0;
  std::vector<double> curve_ouid, curve_auid;
};

// Everything computed for one sequence, or for several combined.
struct SequenceMetrics {
  std::string name;
  HotaResult hota;
  ClearResult clear;
  IdentityResult identity;
  std::vector<EaoCredits> eao_credits;  // one per ground-truth id (pooled when combined)
  EaoResult eao;
  long num_frames = 0, num_gt_dets = 0, num_tracker_dets = 0, num_gt_ids = 0, num_tracker_ids = 0;
};

}  // namespace skytrack::eval
