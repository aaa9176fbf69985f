#include "experiment/search.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "core/error.h"
#include "core/mot_io.h"

namespace skytrack::experiment {

bool Target::Met(double value) const {
  switch (op) {
    case Op::kGreaterEqual: return value >= threshold;
    case Op::kLessEqual: return value <= threshold;
    case Op::kGreater: return value > threshold;
    case Op::kLess: return value < threshold;
  }
  return false;
}

std::string Target::Text() const {
  const char* ops[] = {">=", "<=", ">", "<"};
  return metric + ops[static_cast<int>(op)] + FormatNumber(threshold);
}

Target ParseTarget(const std::string& text) {
  const auto fail = [&](const std::string& rule) {
    return InputError(SourceLocation{}, "--target", text, rule);
  };
  const std::string form =
      "must be METRIC OP NUMBER with OP one of >=, <=, >, < (e.g. IDSW<=0 or IDF1>=0.6; METRIC "
      "a numeric field of a configuration's scores, nested keys joined by '.')";
  const size_t op_at = text.find_first_of("<>");
  if (op_at == std::string::npos) throw fail(form);
  Target t;
  size_t after = op_at + 1;
  const bool eq = after < text.size() && text[after] == '=';
  if (eq) ++after;
  if (text[op_at] == '>') t.op = eq ? Target::Op::kGreaterEqual : Target::Op::kGreater;
  else t.op = eq ? Target::Op::kLessEqual : Target::Op::kLess;
  auto trim = [](std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(s.begin());
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    return s;
  };
  t.metric = trim(text.substr(0, op_at));
  const std::string number = trim(text.substr(after));
  if (t.metric.empty()) throw fail(form);
  for (char c : t.metric)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-'))
      throw fail("the metric name " + t.metric + " may hold letters, digits, '_', '-' and '.' only; " + form);
  char* end = nullptr;
  const double v = number.empty() ? 0 : std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(v))
    throw fail("the threshold is not a finite number; " + form);
  t.threshold = v;
  return t;
}

Bisection::Bisection(size_t count) : count_(count), hi_(count == 0 ? 0 : count - 1) {
  if (count == 0) throw std::invalid_argument("Bisection: no values");
}

std::vector<size_t> Bisection::Pending() const {
  if (Done()) return {};
  std::vector<size_t> out;
  // First the two ends, then the middle of the interval that holds the boundary.
  for (size_t i : {size_t{0}, count_ - 1})
    if (!probes_.count(i) && (out.empty() || out.back() != i)) out.push_back(i);
  if (!out.empty()) return out;
  out.push_back(lo_ + (hi_ - lo_) / 2);
  return out;
}

void Bisection::Record(size_t index, bool pass) {
  const std::vector<size_t> pending = Pending();
  bool wanted = false;
  for (size_t i : pending) wanted = wanted || i == index;
  if (!wanted) throw std::invalid_argument("Bisection::Record: index not pending");
  probes_[index] = pass;
  if (probes_.count(0) && probes_.count(count_ - 1)) {
    if (index == 0 || index == count_ - 1) {
      const bool low = probes_.at(0), high = probes_.at(count_ - 1);
      if (low && high) {
        outcome_ = Outcome::kAllPass;
        last_pass_ = count_ - 1;
        first_fail_ = count_;
        return;
      }
      if (!low && !high) {
        outcome_ = Outcome::kAllFail;
        first_fail_ = 0;
        last_pass_ = count_;
        return;
      }
      passes_low_ = low;
      lo_ = 0;
      hi_ = count_ - 1;
    } else if (pass == probes_.at(lo_)) {
      lo_ = index;
    } else {
      hi_ = index;
    }
    Advance();
  }
}

void Bisection::Advance() {
  if (hi_ - lo_ > 1) return;
  outcome_ = Outcome::kBoundary;
  last_pass_ = passes_low_ ? lo_ : hi_;
  first_fail_ = passes_low_ ? hi_ : lo_;
}

Bisection Bisect(size_t count, const std::function<bool(size_t)>& pass) {
  Bisection b(count);
  while (!b.Done())
    for (size_t i : b.Pending()) b.Record(i, pass(i));
  return b;
}

}  // namespace skytrack::experiment
