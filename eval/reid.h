#pragma once
// The Market-1501 re-identification protocol (Zheng et al., "Scalable Person Re-identification: A
// Benchmark", ICCV 2015), torch-free: each query is ranked against the whole gallery by distance.
//
// Per query q (identity i, camera c), over the gallery sorted by ascending distance (ties: lower
// gallery index first):
//   - junk, left out of the ranking: entries of identity i seen by camera c (the same camera
//     shows the same pass of that person, not a re-identification), and entries of identity -1
//     (Market-1501's "junk" images, which have zero influence);
//   - good: entries of identity i from another camera;
//   - everything else (other identities, and Market-1501's distractors, identity 0) is a miss.
// CMC: Rank-k = fraction of queries whose first good entry is within the first k ranked entries.
// AP: mean over the good entries of the precision at each one's rank (non-interpolated, as
// torchreid / sklearn's average_precision_score); mAP = mean AP over the queries.
// A query with no good entry in the gallery is not scored (counted in `skipped_queries`).
#include <string>
#include <vector>

namespace skytrack::eval {

// One image of a re-identification split.
struct ReidEntry {
  int identity = 0;   // -1 junk, 0 distractor, >0 a person or vehicle
  int camera = 0;
};

struct ReidScores {
  double rank1 = 0, rank5 = 0, rank10 = 0, mAP = 0;  // fractions in [0, 1]
  int queries = 0;          // queries scored
  int skipped_queries = 0;  // queries without any good gallery entry
};

// Scores the queries for which `use_query` is true (all when it is empty). `distance` is the
// row-major query x gallery matrix: distance[q * gallery.size() + g]. Throws std::invalid_argument
// when the sizes disagree.
ReidScores EvaluateReid(const std::vector<ReidEntry>& query, const std::vector<ReidEntry>& gallery,
                        const std::vector<float>& distance,
                        const std::vector<bool>& use_query = {});

// The 1-based CMC rank of the first good entry and the AP of one query (rank 0 and AP 0 when it
// has no good entry); the building block of EvaluateReid.
// With top_k > 0, `nearest` holds the gallery indices of the query's top_k first ranked
// (non-junk) entries, nearest first.
struct QueryResult {
  int first_good_rank = 0;
  double average_precision = 0;
  int good = 0;
  std::vector<int> nearest;
};
QueryResult EvaluateQuery(const ReidEntry& query, const std::vector<ReidEntry>& gallery,
                          const float* distance_row, int top_k = 0);

}  // namespace skytrack::eval
