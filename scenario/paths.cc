// Numeric fields by key path: a walk down schema::Serialize that follows one path, so that the
// keys, list indices and ranges are the reader's own (schema.h).
#include "scenario/paths.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "scenario/internal.h"
#include "scenario/schema.h"

namespace skytrack::scenario {
namespace {

using internal::IsOptional;
using internal::IsStdArray;
using internal::IsVector;
using schema::Need;
using schema::Rule;

// The largest unsigned value a double holds exactly (seeds above it cannot be varied).
constexpr double kMaxExactUnsigned = 9007199254740992.0;  // 2^53

// One step of a path: a key ("detector") or a list index ("[3]").
struct Step {
  std::string key;  // empty for an index
  size_t index = 0;
};

bool SplitPath(const std::string& path, std::vector<Step>* steps) {
  size_t i = 0;
  const size_t n = path.size();
  if (n == 0) return false;
  while (i < n) {
    if (path[i] == '[') {
      const size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) return false;
      Step s;
      for (size_t k = i + 1; k < close; ++k) {
        if (!std::isdigit(static_cast<unsigned char>(path[k]))) return false;
        s.index = s.index * 10 + static_cast<size_t>(path[k] - '0');
        if (s.index > 1000000000) return false;
      }
      steps->push_back(s);
      i = close + 1;
      if (i < n && path[i] == '.') {
        ++i;
        if (i == n || path[i] == '[' || path[i] == '.') return false;
      }
      continue;
    }
    size_t end = i;
    while (end < n && path[end] != '.' && path[end] != '[') ++end;
    if (end == i) return false;
    steps->push_back(Step{path.substr(i, end - i), 0});
    i = end;
    if (i < n && path[i] == '.') {
      ++i;
      if (i == n || path[i] == '.' || path[i] == '[') return false;
    }
  }
  return true;
}

// Lists a struct's keys (for messages).
class KeyLister final {
 public:
  template <class T>
  void Field(const char* key, T&, const Rule& = schema::Any(), Need = Need::kOptional) {
    text += (text.empty() ? "" : ", ") + std::string(key);
  }
  std::string text;
};

template <class T>
std::string KeysOf(T& v) {
  KeyLister l;
  schema::Serialize(l, v);
  return l.text;
}

template <class T>
constexpr bool IsStruct() {
  return std::is_class_v<T> && !std::is_same_v<T, std::string> && !IsOptional<T>::value &&
         !IsVector<T>::value && !IsStdArray<T>::value;
}

// Follows the steps from the top-level scenario; at the end records a pointer to the number.
class Walker final {
 public:
  explicit Walker(std::vector<Step> steps) : steps_(std::move(steps)) {}

  template <class T>
  void Walk(T& v, size_t pos, const std::string& at, const Rule& rule) {
    if (pos == steps_.size()) {
      Record(v, at, rule);
      return;
    }
    const Step& step = steps_[pos];
    if constexpr (IsOptional<T>::value) {
      if (!v) {
        why = at + " is not set (~), so it has no " + (step.key.empty() ? "items" : "keys");
        return;
      }
      Walk(*v, pos, at, rule);
    } else if constexpr (IsVector<T>::value || IsStdArray<T>::value) {
      if (!step.key.empty()) {
        why = at + " is a list; name one of its items by index, e.g. " + schema::Index(at, 0);
        return;
      }
      if (step.index >= v.size()) {
        why = at + " has " + std::to_string(v.size()) + (v.size() == 1 ? " item" : " items") +
              "; there is no " + schema::Index(at, step.index);
        return;
      }
      Walk(v[step.index], pos + 1, schema::Index(at, step.index), rule);
    } else if constexpr (IsStruct<T>()) {
      if (step.key.empty()) {
        why = (at.empty() ? std::string("the scenario") : at) + " is a map of keys, not a list";
        return;
      }
      FieldArchive archive{this, pos, at, false};
      schema::Serialize(archive, v);
      if (!archive.found)
        why = (at.empty() ? std::string("the scenario") : at) + " has no key " + step.key +
              " (its keys: " + KeysOf(v) + ")";
    } else {
      why = at + " is a single value, so it has no " +
            (step.key.empty() ? std::string("items") : "key " + step.key);
    }
  }

  std::string why;
  NumericFieldInfo info;
  double* real = nullptr;
  int* integer = nullptr;
  uint64_t* unsigned_value = nullptr;
  std::optional<double>* optional_real = nullptr;

 private:
  // The archive that finds the key of the next step in one struct.
  struct FieldArchive {
    Walker* walker;
    size_t pos;
    std::string at;
    bool found;
    template <class T>
    void Field(const char* key, T& value, const Rule& rule = schema::Any(),
               Need = Need::kOptional) {
      if (found || walker->steps_[pos].key != key) return;
      found = true;
      walker->Walk(value, pos + 1, schema::Child(at, key), rule);
    }
  };

  void SetRange(const Rule& rule) {
    if (rule.kind != Rule::Kind::kRange) return;
    info.has_range = true;
    info.lo = rule.lo;
    info.hi = rule.hi;
    info.lo_open = rule.lo_open;
    info.hi_open = rule.hi_open;
  }

  template <class T>
  void Record(T& v, const std::string& at, const Rule& rule) {
    info.path = at;
    if constexpr (std::is_same_v<T, double>) {
      info.kind = NumberKind::kReal;
      SetRange(rule);
      real = &v;
    } else if constexpr (std::is_same_v<T, std::optional<double>>) {
      info.kind = NumberKind::kReal;
      info.optional = true;
      SetRange(rule);
      optional_real = &v;
    } else if constexpr (std::is_same_v<T, int>) {
      info.kind = NumberKind::kInteger;
      SetRange(rule);
      integer = &v;
    } else if constexpr (std::is_same_v<T, uint64_t>) {
      info.kind = NumberKind::kUnsigned;
      unsigned_value = &v;
    } else if constexpr (std::is_same_v<T, bool>) {
      why = at + " is not a number (true or false)";
    } else if constexpr (std::is_enum_v<T>) {
      why = at + " is not a number (one of: " + schema::EnumNameList<T>() + ")";
    } else if constexpr (std::is_same_v<T, std::string>) {
      why = at + " is not a number (text)";
    } else if constexpr (IsVector<T>::value || IsStdArray<T>::value) {
      why = at + " is a list, not a number; name one of its items, e.g. " + schema::Index(at, 0);
    } else if constexpr (IsOptional<T>::value) {
      why = at + " is not a number";
    } else {
      why = at + " is a map of keys, not a number (its keys: " + KeysOf(v) + ")";
    }
  }

  std::vector<Step> steps_;
};

// Walks `path` in `s`; false (with *why) when it names no number.
bool Locate(Scenario& s, const std::string& path, Walker* w, std::string* why) {
  std::vector<Step> steps;
  if (!SplitPath(path, &steps)) {
    if (why)
      *why = "is not a key path (keys joined by '.', list items as [N], e.g. "
             "events[0].last_frame)";
    return false;
  }
  *w = Walker(std::move(steps));
  w->Walk(s, 0, "", schema::Any());
  const bool found = w->real || w->integer || w->unsigned_value || w->optional_real;
  if (!found && why) *why = w->why;
  return found;
}

}  // namespace

std::optional<NumericFieldInfo> FindNumericField(const Scenario& scenario, const std::string& path,
                                                 std::string* why) {
  Scenario copy = scenario;
  Walker w({});
  if (!Locate(copy, path, &w, why)) return std::nullopt;
  return w.info;
}

std::string CheckNumericValue(const NumericFieldInfo& field, double value) {
  if (!std::isfinite(value)) return "must be a finite number";
  if (field.kind != NumberKind::kReal && value != std::floor(value)) return "must be an integer";
  if (field.kind == NumberKind::kUnsigned && (value < 0 || value > kMaxExactUnsigned))
    return "must be an integer in [0, 9007199254740992]";
  if (field.kind == NumberKind::kInteger && (value < -2147483648.0 || value > 2147483647.0))
    return "must be an integer in [-2147483648, 2147483647]";
  if (field.has_range) {
    schema::Rule r = schema::Range(field.lo, field.lo_open, field.hi, field.hi_open);
    if (!internal::InRange(value, r))
      return internal::RangeText(r, field.kind != NumberKind::kReal);
  }
  return "";
}

void SetNumericField(Scenario* scenario, const std::string& path, double value) {
  Walker w({});
  std::string why;
  if (!Locate(*scenario, path, &w, &why))
    throw std::invalid_argument("SetNumericField: " + path + ": " + why);
  if (w.real) *w.real = value;
  if (w.optional_real) *w.optional_real = value;
  if (w.integer) *w.integer = static_cast<int>(value);
  if (w.unsigned_value) *w.unsigned_value = static_cast<uint64_t>(value);
}

std::optional<double> GetNumericField(const Scenario& scenario, const std::string& path) {
  Scenario copy = scenario;
  Walker w({});
  if (!Locate(copy, path, &w, nullptr)) return std::nullopt;
  if (w.real) return *w.real;
  if (w.optional_real) return *w.optional_real;
  if (w.integer) return static_cast<double>(*w.integer);
  return static_cast<double>(*w.unsigned_value);
}

}  // namespace skytrack::scenario
