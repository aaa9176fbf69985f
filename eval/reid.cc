#include "eval/reid.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace skytrack::eval {

QueryResult EvaluateQuery(const ReidEntry& query, const std::vector<ReidEntry>& gallery,
                          const float* distance_row, int top_k) {
  std::vector<int> order(gallery.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return distance_row[a] < distance_row[b]; });
  QueryResult r;
  int rank = 0;  // rank among the non-junk entries
  double precision_sum = 0;
  for (int g : order) {
    const ReidEntry& e = gallery[static_cast<size_t>(g)];
    const bool same_id = e.identity == query.identity;
    if (e.identity == -1 || (same_id && e.camera == query.camera)) continue;  // junk
    ++rank;
    if (rank <= top_k) r.nearest.push_back(g);
    if (!same_id) continue;
    ++r.good;
    if (r.first_good_rank == 0) r.first_good_rank = rank;
    precision_sum += static_cast<double>(r.good) / rank;
  }
  if (r.good > 0) r.average_precision = precision_sum / r.good;
  return r;
}

ReidScores EvaluateReid(const std::vector<ReidEntry>& query, const std::vector<ReidEntry>& gallery,
                        const std::vector<float>& distance, const std::vector<bool>& use_query) {
  if (distance.size() != query.size() * gallery.size())
    throw std::invalid_argument("EvaluateReid: distance matrix is not queries x gallery");
  if (!use_query.empty() && use_query.size() != query.size())
    throw std::invalid_argument("EvaluateReid: use_query size differs from the queries");
  ReidScores s;
  double ap_sum = 0;
  int hit1 = 0, hit5 = 0, hit10 = 0;
  for (size_t q = 0; q < query.size(); ++q) {
    if (!use_query.empty() && !use_query[q]) continue;
    const QueryResult r = EvaluateQuery(query[q], gallery, distance.data() + q * gallery.size());
    if (r.good == 0) {
      ++s.skipped_queries;
      continue;
    }
    ++s.queries;
    ap_sum += r.average_precision;
    hit1 += r.first_good_rank <= 1;
    hit5 += r.first_good_rank <= 5;
    hit10 += r.first_good_rank <= 10;
  }
  if (s.queries > 0) {
    const double n = s.queries;
    s.rank1 = hit1 / n;
    s.rank5 = hit5 / n;
    s.rank10 = hit10 / n;
    s.mAP = ap_sum / n;
  }
  return s;
}

}  // namespace skytrack::eval
