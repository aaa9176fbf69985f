#pragma once
// Identity metrics: IDF1, IDP, IDR, IDTP, IDFN, IDFP.
#include <vector>

#include "eval/results.h"
#include "eval/sequence.h"

namespace skytrack::eval {

// E. Ristani et al., "Performance Measures and a Data Set for Multi-Target, Multi-Camera
// Tracking", ECCV workshops 2016; TrackEval's metrics/identity.py. c(g, t) counts the frames where
// gt id g and tracker id t overlap with IoU >= 0.5 (no epsilon, as TrackEval). One global
// one-to-one assignment of gt ids to tracker ids maximises the sum of c; IDTP is that sum,
// IDFN = gt rows - IDTP, IDFP = tracker rows - IDTP, IDR = IDTP / (IDTP + IDFN),
// IDP = IDTP / (IDTP + IDFP), IDF1 = IDTP / (IDTP + (IDFN + IDFP) / 2).
// TrackEval solves the same problem as an (ids + ids) square matrix with dummy rows and columns
// that cost 1e10; its optimum minimises IDFN + IDFP = rows - 2 sum c, so solving the rectangular
// problem over the ids that overlap at all gives the same (integer) counts.
IdentityResult ComputeIdentity(const SequenceData& seq);

// Sums the counts and recomputes the ratios.
IdentityResult CombineIdentity(const std::vector<const IdentityResult*>& parts);

}  // namespace skytrack::eval
