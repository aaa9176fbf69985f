#pragma once
// Breaking points (docs/sweeps.md "Breaking points"): the target a configuration must meet, and
// the bisection that finds where, over an ordered set of parameter values, it stops meeting it.
// Pure algorithms: no simulator, no files (experiment/sweep.h drives them with real samples).
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace skytrack::experiment {

// METRIC OP THRESHOLD, e.g. "IDSW<=0", "IDF1>=0.6", "scorecard.identity_kept >= 0.9": METRIC
// names a numeric field of a configuration's scores (scores.json, nested keys joined by '.'),
// OP is one of >=, <=, >, <.
struct Target {
  enum class Op { kGreaterEqual, kLessEqual, kGreater, kLess };
  std::string metric;
  Op op = Op::kGreaterEqual;
  double threshold = 0;

  bool Met(double value) const;
  std::string Text() const;  // "IDSW<=0"
};

// Throws InputError "--target: TEXT: must be METRIC OP NUMBER ..." on anything else.
Target ParseTarget(const std::string& text);

// Bisection for the boundary of a monotone pass/fail predicate over the indices 0..count-1 of an
// ordered set of values. The two ends are probed first: when they agree (both pass or both fail)
// the search ends there (monotone: every value between does the same); otherwise the interval
// [lo, hi] with pass(lo) != pass(hi) is halved until lo + 1 == hi. At most 2 + ceil(log2(count))
// probes. The predicate's direction does not matter (passing low and failing high, or the reverse).
class Bisection final {
 public:
  enum class Outcome { kRunning, kBoundary, kAllPass, kAllFail };

  explicit Bisection(size_t count);  // count >= 1

  // The indices whose pass/fail is needed next, ascending; empty once done.
  std::vector<size_t> Pending() const;
  // Records the outcome at an index Pending() listed (others: std::invalid_argument).
  void Record(size_t index, bool pass);
  bool Done() const { return outcome_ != Outcome::kRunning; }
  Outcome outcome() const { return outcome_; }
  // kBoundary: the passing and the failing index of the boundary pair (|difference| == 1).
  // kAllPass: both ends pass; last_pass() = count - 1, first_fail() = count (none).
  // kAllFail: both ends fail; first_fail() = 0, last_pass() = count (none).
  size_t last_pass() const { return last_pass_; }
  size_t first_fail() const { return first_fail_; }
  // True when the passing side is the low end (e.g. short gaps pass, long ones fail).
  bool passes_low() const { return passes_low_; }
  // Every probe recorded: index -> pass.
  const std::map<size_t, bool>& probes() const { return probes_; }

 private:
  void Advance();

  size_t count_;
  size_t lo_ = 0, hi_ = 0;
  Outcome outcome_ = Outcome::kRunning;
  size_t last_pass_ = 0, first_fail_ = 0;
  bool passes_low_ = true;
  std::map<size_t, bool> probes_;
};

// Runs a Bisection to the end against `pass` (for tests and for callers that probe one at a time).
Bisection Bisect(size_t count, const std::function<bool(size_t)>& pass);

}  // namespace skytrack::experiment
