#pragma once
// The one merge rule of the counters an associator reports (Associator::Stats(); the full list
// is in tracker/README.md "Counters"): flat snake_case names, unit last, one name per quantity.
// Parts report disjoint names, so a name reported twice is a programming error, not a sum or an
// overwrite.
#include <map>
#include <string>

#include "tracker/comparator.h"
#include "tracker/hypothesiser.h"

namespace skytrack::tracker {

// Adds every entry of `from` to *into. A key already in *into throws std::logic_error
// "counter reported twice: KEY" (*into keeps the entries added before it).
void MergeCounters(const std::map<std::string, double>& from, std::map<std::string, double>* into);

// What every associator reports for its gate-and-score step and its comparator, with the same
// names in all of them: the step's "compare_calls", "compare_skipped", "non_finite_scores";
// the comparator's health "non_positive_definite", "non_finite" (NumericalHealth's fields; for
// a fuser the sums over its children); and the comparator's Counters(), merged by MergeCounters.
std::map<std::string, double> ScoringCounters(const HypothesiserCounters& step,
                                              const SignatureComparator& comparator);

}  // namespace skytrack::tracker
