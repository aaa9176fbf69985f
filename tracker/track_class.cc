#include "tracker/track_class.h"

#include <map>

namespace skytrack::tracker {

void LabelTrackClasses(std::vector<TrackBox>* rows) {
  // Votes per track id and class; std::map iterates classes in increasing order, so a strict
  // '>' keeps the smaller class on a tie.
  std::map<int, std::map<int, long>> votes;
  for (const TrackBox& r : *rows)
    if (r.class_id >= 1) ++votes[r.id][r.class_id];
  std::map<int, int> class_of;
  for (const auto& [id, counts] : votes) {
    int best = -1;
    long best_n = 0;
    for (const auto& [c, n] : counts) {
      if (n > best_n) {
        best = c;
        best_n = n;
      }
    }
    class_of[id] = best;
  }
  for (TrackBox& r : *rows) {
    const auto it = class_of.find(r.id);
    r.class_id = it == class_of.end() ? -1 : it->second;
  }
}

}  // namespace skytrack::tracker
