#pragma once
// The evaluation front end: every metric of one sequence, combining sequences, JSON and table.
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.h"
#include "eval/results.h"

namespace skytrack::eval {

// Ground truth and tracker output of one sequence, with the names used in error messages.
struct SequenceInput {
  std::string name;
  std::vector<GroundTruthBox> gt;
  std::vector<TrackBox> tracks;
  std::string gt_source = "ground truth";
  std::string tracks_source = "tracks";
};

// HOTA, CLEAR, identity and EAO of one sequence (see hota.h, clear.h, identity.h, eao.h and
// docs/metrics.md). Ground-truth rows with consider == false and the tracker boxes matched to them
// are removed first (sequence.h). Throws InputError on an id repeated within a frame.
SequenceMetrics EvaluateSequence(const SequenceInput& input);

// The OVERALL row: counts summed and ratios recomputed as TrackEval's combine_sequences; EAO from
// the pooled per-gt credit lists of all sequences (one length-interval over all tracks).
SequenceMetrics CombineSequences(const std::vector<SequenceMetrics>& parts,
                                 const std::string& name = "OVERALL");

// Every metric of one result under its public name: HOTA, DetA, AssA, LocA, DetRe, DetPr, AssRe,
// AssPr (means over alpha), MOTA, MOTP, MODA, TP, FN, FP, IDSW, Frag, MT, PT, ML, IDF1, IDP, IDR,
// IDTP, IDFN, IDFP, EAO_oUID, EAO_aUID, EAO_interval [lo, hi], EAO_curve_oUID, EAO_curve_aUID
// (Phi(N), N = 1..max L), plus "alpha" and the per-alpha arrays under "<name>_per_alpha" and
// counts of frames, rows and ids.
nlohmann::json MetricsToJson(const SequenceMetrics& m);

// The `skytrack eval` document: {"sequences": {name: metrics...}, "OVERALL": metrics}.
nlohmann::json EvaluationToJson(const std::vector<SequenceMetrics>& sequences,
                                const SequenceMetrics& overall);

// A readable fixed-width table, one row per result (percentages for ratios, EAO in [0, 1]).
void PrintTable(std::ostream& out, const std::vector<const SequenceMetrics*>& rows);

}  // namespace skytrack::eval
