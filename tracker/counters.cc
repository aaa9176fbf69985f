#include "tracker/counters.h"

#include <stdexcept>

namespace skytrack::tracker {

void MergeCounters(const std::map<std::string, double>& from, std::map<std::string, double>* into) {
  for (const auto& [key, value] : from) {
    if (!into->emplace(key, value).second) {
      throw std::logic_error("counter reported twice: " + key);
    }
  }
}

std::map<std::string, double> ScoringCounters(const HypothesiserCounters& step,
                                              const SignatureComparator& comparator) {
  const NumericalHealth h = comparator.health();
  std::map<std::string, double> s = {
      {"compare_calls", static_cast<double>(step.compare_calls)},
      {"compare_skipped", static_cast<double>(step.compare_skipped)},
      {"non_finite_scores", static_cast<double>(step.non_finite_scores)},
      {"non_positive_definite", static_cast<double>(h.non_positive_definite)},
      {"non_finite", static_cast<double>(h.non_finite)},
  };
  MergeCounters(comparator.Counters(), &s);
  return s;
}

}  // namespace skytrack::tracker
