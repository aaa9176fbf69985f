#pragma once
// HOTA family: HOTA, DetA, AssA, LocA, DetRe, DetPr, AssRe, AssPr per localisation threshold.
#include <vector>

#include "eval/results.h"
#include "eval/sequence.h"

namespace skytrack::eval {

// Higher Order Tracking Accuracy, J. Luiten et al., "HOTA: A Higher Order Metric for Evaluating
// Multi-Object Tracking", IJCV 129, 2021; algorithm of TrackEval's metrics/hota.py:
//  1. Global alignment: for every frame, S = IoU matrix, sim_iou = S / (row sum + column sum - S)
//     (0 where the denominator <= machine epsilon), summed per (gt id, tracker id) into P.
//     A(g, t) = P / (n_g + n_t - P) with n_g, n_t the ids' detection counts.
//  2. Per frame, one Hungarian assignment maximising A(g, t) * IoU; for each alpha the matched
//     pairs with IoU >= alpha - eps are true positives (TP), the rest of the rows FN / FP.
//  3. Per alpha: AssA = sum over matched pairs c of TPA(c) / (n_g + n_t - TPA(c)), averaged over
//     TPs (TPA = matches of that id pair); AssRe, AssPr likewise with n_g or n_t alone;
//     LocA = mean IoU of TPs (1 when there are none); DetA = TP / (TP + FN + FP),
//     DetRe = TP / (TP + FN), DetPr = TP / (TP + FP), HOTA = sqrt(DetA * AssA).
// An empty tracker (or ground-truth) sequence gives all FN (FP), LocA 1 and every ratio 0.
HotaResult ComputeHota(const SequenceData& seq);

// Combines sequences as TrackEval's combine_sequences: TP, FN, FP summed; AssA, AssRe, AssPr
// averaged weighted by TP; LocA weighted by TP; the rest recomputed from the sums.
HotaResult CombineHota(const std::vector<const HotaResult*>& parts);

}  // namespace skytrack::eval
