#pragma once
// Expected average overlap for multi-object tracking, original-UID and any-UID (docs/metrics.md).
#include <utility>
#include <vector>

#include "eval/results.h"
#include "eval/sequence.h"

namespace skytrack::eval {

// Per-gt credit lists phi_g(k), k = 1..L_g over the frames where g is present, in frame order.
// Per frame, gt and tracker boxes are matched one-to-one by a Hungarian assignment maximising the
// IoU over pairs with IoU >= 0.5. phi_g(k) is the IoU of g's match, or 0, where
//  - oUID: only the tracker id first ever matched to g earns credit;
//  - aUID: any tracker id earns credit unless it has been matched to a different gt id in this or
//    an earlier frame (so a tracker id earns nothing once it has touched two gt ids).
// Result index = relabelled gt id.
std::vector<EaoCredits> ComputeEaoCredits(const SequenceData& seq);

// Gaussian kernel density of the track lengths, VOT legacy toolkit (gmm_estimate.m bandwidth):
// mu, s2 = mean and population variance of the lengths, z_i = (L_i - mu) / sqrt(s2),
// G = (4 / (3n))^(2/5), A = 1/G, m_ij = (z_i - z_j)^2 A,
// Rf2 = sum_{i<=j} eta_ij / n^2 (2 pi)^(-1/2) sqrt(A) exp(-m_ij / 2) A^2 (m_ij^2 - 6 m_ij + 3)
// (eta 1 on the diagonal, 2 off it), h = (1 / (n sqrt(4 pi) Rf2))^(1/5); kernel variance s2 h^2.
// Returns the density at x = 1..max L (index x - 1), normalised to sum 1. Needs at least two
// distinct lengths (std::invalid_argument otherwise).
std::vector<double> LengthDensity(const std::vector<int>& lengths);

// The kernel variance s2 h^2 of LengthDensity, in squared frames (for tests and docs).
double LengthKernelVariance(const std::vector<int>& lengths);

// The EAO length interval [N_lo, N_hi], VOT's analyze_average_expected_overlap.m: start at the
// density's peak (the first maximum) and grow one step at a time toward the larger neighbour
// (ties grow the high end; a side at its boundary stops) until the interval holds >= half the
// mass. Fewer than two distinct lengths: [1, max L]. No lengths: [0, 0].
std::pair<int, int> EaoInterval(const std::vector<int>& lengths);

// Phi(N) = mean over {g : L_g >= N} of mean(phi_g(1..N)) for N = 1..max L, and
// EAO = mean of Phi(N) over N in the interval; both id rules. No gt tracks: EAO 0, interval
// [0, 0], empty curves.
EaoResult ComputeEao(const std::vector<EaoCredits>& credits);

}  // namespace skytrack::eval
